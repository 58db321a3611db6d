#!/usr/bin/python3
"""The paper's Appendix C (A^U of packings against p N^2) and Appendix E (the anisotropy of stable
and indefinite modulus tensors), from a `granvox run` store and a `granvox random-tensors` file.

usage: /usr/bin/python3 tools/plot_stability.py STORE.h5 [--random RANDOM.h5] [--au-png F]
                                               [--stability-png F] [--json F]

STORE.h5: a run store (docs/FORMAT.md, "Run store"); every member's every pressure with its
moduli/linear fields (A_U, A_G, A_C, min_eigenvalue, pressure, N) is read with h5py, nothing is
recomputed. RANDOM.h5: random tensors (docs/FORMAT.md); its smallest delta (the paper uses 1e-5,
strongly cubic) is sampled as the paper does, half stable (every eigenvalue of C > 0) and half
indefinite, as many of each as the rarer class has.

Appendix C. A packing's C near jamming is indefinite (its smallest eigenvalue < 0), and then
A^U = 5 G_V/G_R + K_V/K_R - 6 is not bounded below by 0: G_R, K_R are Reuss averages of an
indefinite compliance and may be negative, where the library leaves A_U undefined (NaN). The tool
evaluates the formula as written from the stored G_V, G_R, K_V, K_R (what a reader of the paper
computes) and reports per half decade of p N^2: the tensors, how many have no finite value (C
singular), the fraction of indefinite tensors, and three treatments: the median of the formula
over all tensors (negative where most are indefinite), the median A^U over the positive-definite
ones only (the library's defined A_U), and the median |formula| over all.

Appendix E. Per class (stable, indefinite): the region of (A_C, A_G) where the 2D histogram of
(log10 A_C, log10 A_G) (bins of 0.1) holds probability >= 1e-4 after a Savitzky-Golay filter of
order 2 and window 9 along each axis (scipy.signal.savgol_filter, the paper's smoothing), for the
random tensors and for the packings with 0.3 < p N^2 < 3, with the counts and the largest and
median A_G of each class. --json writes every number printed.
"""

import argparse
import json
import sys

import h5py
import numpy as np


def num(v):
    """A report value as a float (None, JSON's null, as NaN)."""
    return float("nan") if v is None else v


def read_store(path):
    rows = []
    with h5py.File(path, "r") as f:
        for name, member in f["members"].items():
            for key, entry in member.items():
                if not key.startswith("p") or "moduli/linear" not in entry:
                    continue
                m = entry["moduli/linear"].attrs
                # the formula n G_V/G_R + K_V/K_R - (n + 1) as written, n = D(D+1)/2 - 1, also
                # where the library leaves A_U undefined (G_R or K_R <= 0: C not positive definite)
                d = int(m["dimension"])
                n = d * (d + 1) // 2 - 1
                with np.errstate(divide="ignore", invalid="ignore"):
                    formula = (n * float(m["G_V"]) / float(m["G_R"]) + float(m["K_V"]) /
                               float(m["K_R"]) - (n + 1))
                rows.append((float(m["N"]), float(m["pressure"]), formula,
                             float(m["A_G"]), float(m["A_C"]), float(m["min_eigenvalue"])))
    return np.array(rows, dtype=float).reshape(-1, 6)


def universal_index(data):
    n, p, au, _, _, lam = data.T
    x = np.log10(p * n * n)
    edges = np.arange(np.floor(2 * x.min()) / 2, np.ceil(2 * x.max()) / 2 + 0.5, 0.5)
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        here = (x >= lo) & (x < hi)
        sel = here & np.isfinite(au)
        if here.sum() == 0:
            continue
        pd = sel & (lam > 0)
        out.append({"pN2_log10_lo": float(lo), "pN2_log10_hi": float(hi),
                    "tensors": int(here.sum()), "formula_not_finite": int((here & ~sel).sum()),
                    "count": int(sel.sum()),
                    "indefinite_fraction": float(np.mean(lam[here] <= 0)),
                    "median_A_U_all": float(np.median(au[sel])) if sel.any() else None,
                    "median_A_U_positive_definite": float(np.median(au[pd])) if pd.any() else None,
                    "positive_definite": int(pd.sum()),
                    "median_abs_A_U_all": float(np.median(np.abs(au[sel]))) if sel.any() else None})
    return out


def smoothed_region(ag, ac, bins):
    from scipy.signal import savgol_filter
    ok = np.isfinite(ac) & np.isfinite(ag) & (ag > 0) & (ac > 0)
    h, xe, ye = np.histogram2d(np.log10(ac[ok]), np.log10(ag[ok]), bins=[bins, bins])
    prob = h / max(h.sum(), 1)
    prob = savgol_filter(savgol_filter(prob, 9, 2, axis=0), 9, 2, axis=1)
    xc, yc = (xe[1:] + xe[:-1]) / 2, (ye[1:] + ye[:-1]) / 2
    return xc, yc, prob >= 1e-4


def classes(ag, ac, stable):
    out = {}
    for name, sel in (("stable", stable), ("indefinite", ~stable)):
        good = sel & np.isfinite(ag) & (ag > 0)
        out[name] = {"count": int(sel.sum()),
                     "max_A_G": float(ag[good].max()) if good.any() else None,
                     "median_A_G": float(np.median(ag[good])) if good.any() else None,
                     "median_A_C": float(np.nanmedian(ac[good])) if good.any() else None}
    return out


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store")
    parser.add_argument("--random", default="")
    parser.add_argument("--au-png", default="")
    parser.add_argument("--stability-png", default="")
    parser.add_argument("--json", default="")
    args = parser.parse_args(argv)
    data = read_store(args.store)
    if len(data) == 0:
        sys.exit(f"{args.store}: no measured packings")
    report = {"store": args.store, "tensors": int(len(data)), "appendix_C": universal_index(data)}
    print(f"{len(data)} packings' tensors from {args.store}")
    print(f"{'log10 pN2':>12} {'C':>6} {'no A^U':>6} {'indef.':>7} {'med A^U':>10} "
          f"{'med A^U pd':>11} {'(n pd)':>6} {'med |A^U|':>10}")
    for b in report["appendix_C"]:
        pd = b["median_A_U_positive_definite"]
        print(f"{b['pN2_log10_lo']:5.1f}..{b['pN2_log10_hi']:5.1f} {b['tensors']:6d} "
              f"{b['formula_not_finite']:6d} "
              f"{b['indefinite_fraction']:7.3f} {num(b['median_A_U_all']):10.3g} "
              f"{pd if pd is not None else float('nan'):11.3g} {b['positive_definite']:6d} "
              f"{num(b['median_abs_A_U_all']):10.3g}")

    n, p, _, ag, ac, lam = data.T
    near = (p * n * n > 0.3) & (p * n * n < 3)
    report["appendix_E_packings"] = classes(ag[near], ac[near], lam[near] > 0)
    print("packings with 0.3 < p N^2 < 3:", json.dumps(report["appendix_E_packings"]))
    rand = None
    if args.random:
        with h5py.File(args.random, "r") as f:
            delta = f["delta"][()]
            i = int(np.argmin(delta))
            rag, rac, st = f["A_G"][i], f["A_C"][i], f["stable"][i].astype(bool)
        k = min(st.sum(), (~st).sum())
        idx = np.concatenate([np.flatnonzero(st)[:k], np.flatnonzero(~st)[:k]])
        rand = (rag[idx], rac[idx], st[idx])
        report["appendix_E_random"] = {"delta": float(delta[i]), "per_class": int(k),
                                       **classes(*rand)}
        print(f"random tensors, delta = {delta[i]:.0e}, {k} of each class:",
              json.dumps({c: report["appendix_E_random"][c] for c in ("stable", "indefinite")}))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=1)

    if not args.au_png and not args.stability_png:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if args.au_png:
        b = report["appendix_C"]
        x = [10 ** ((r["pN2_log10_lo"] + r["pN2_log10_hi"]) / 2) for r in b]
        fig, ax = plt.subplots(figsize=(5.5, 4.2))
        ax.plot(x, [num(r["median_abs_A_U_all"]) for r in b], "o-", label="median |A^U|, all")
        ax.plot(x, [num(r["median_A_U_positive_definite"]) for r in b], "s-",
                label="median A^U, C pos. definite")
        ax.plot(x, [-num(r["median_A_U_all"]) if num(r["median_A_U_all"]) < 0 else np.nan
                    for r in b],
                "v:", label="-median A^U, all (where < 0)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("$pN^2$")
        ax.set_ylabel("$A^U$")
        ax2 = ax.twinx()
        ax2.plot(x, [r["indefinite_fraction"] for r in b], "k--", lw=1)
        ax2.set_ylabel("fraction with C indefinite (dashed)")
        ax2.set_ylim(0, 1.05)
        ax.legend(fontsize=8, loc="lower left")
        ax.set_title("Appendix C: A^U of PBC packings", fontsize=10)
        fig.tight_layout()
        fig.savefig(args.au_png, dpi=120)
        print(f"wrote {args.au_png}")
    if args.stability_png:
        bins = np.arange(-4, 3.05, 0.1)
        panels = [("packings, 0.3 < pN^2 < 3", (ag[near], ac[near], lam[near] > 0))]
        if rand is not None:
            panels.append((f"random tensors, delta = {report['appendix_E_random']['delta']:.0e}",
                           rand))
        fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4.3), squeeze=False)
        for ax, (title, (a_g, a_c, st)) in zip(axes[0], panels):
            for sel, color, label in ((st, "tab:red", "stable (min eig C > 0)"),
                                      (~st, "tab:blue", "indefinite")):
                if sel.sum() < 2:
                    continue
                xc, yc, region = smoothed_region(a_g[sel], a_c[sel], bins)
                ax.contourf(xc, yc, region.T.astype(float), levels=[0.5, 1.5], colors=[color],
                            alpha=0.35)
                ax.plot([], [], color=color, lw=6, alpha=0.5, label=f"{label} ({sel.sum()})")
            ax.set_xlabel("log10 A_C")
            ax.set_ylabel("log10 A_G")
            ax.set_title(title + "; P >= 1e-4, Savitzky-Golay 2/9", fontsize=9)
            ax.legend(fontsize=8, loc="lower right")
        fig.tight_layout()
        fig.savefig(args.stability_png, dpi=120)
        print(f"wrote {args.stability_png}")


if __name__ == "__main__":
    main(sys.argv[1:])
