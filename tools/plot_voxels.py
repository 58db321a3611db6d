#!/usr/bin/env python3
"""Anisotropy of single voxels (the paper's Fig. 4) and the pressure slope of their shear modulus.

Input: CSV files of examples/voxel_ensemble (one per voxel kind; any D) and, optionally, of
examples/pbc_ensemble (--pbc) for the periodic reference. Writes a figure with, for every voxel
kind, A_G against A_C of every packing and pressure coloured by p N^2 (left), and the ensemble means
A_G = <G_AC>/<G_DC>, A_C = <U_AC>/<sqrt(B_DC G_DC)> (docs/PHYSICS.md section 5) against p N^2 beside
the PBC curve (right). Packings without A_C_defined (G_DC <= 0 or B_DC <= 0) are left out of the A_C denominator and counted.

It also prints, per kind (and for PBC), the fit G = G_0 + lambda_c p of each packing within each
stretch of at least --min-points pressures with one contact network (the `network` column), and
how many stretches have lambda_c > 0 and < 0 (Zhang et al., PRE 108, 034901, 2023: either sign for
walled cells with N <= 16, lambda_c < 0 for every PBC packing with N >= 6), separately for stretches
with G_DC > 0 at every pressure and for those where G_DC <= 0 somewhere (a network close to an
instability, where G passes through a pole and no line fits).

usage: /usr/bin/python3 tools/plot_voxels.py OUT.png VOXELS.csv [VOXELS.csv ...] [--pbc PBC.csv]
       [--min-points 3]
"""
import argparse
import collections
import csv
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402


def load(paths, kind=None):
    rows = []
    for path in paths:
        with open(path) as f:
            for r in csv.DictReader(f):
                r["kind"] = r.get("kind", kind or "pbc")
                rows.append(r)
    return rows


def means(rows):
    """Ensemble means per (kind, D, N, k): pN^2, A_G, A_C, packings, left out of A_C."""
    groups = collections.defaultdict(list)
    for r in rows:
        groups[(r["kind"], int(r["D"]), int(r["N"]), int(r["k"]))].append(r)
    out = []
    for key, rs in sorted(groups.items()):
        pn2 = sum(float(r["pN2"]) for r in rs) / len(rs)
        g_dc = sum(float(r["G_DC"]) for r in rs) / len(rs)
        g_ac = sum(float(r["G_AC"]) for r in rs) / len(rs)
        u_ac = sum(float(r["U_AC"]) for r in rs) / len(rs)
        ok = [r for r in rs if float(r["B_DC"]) > 0 and float(r["G_DC"]) > 0]  # A_C_defined
        den = sum(math.sqrt(float(r["B_DC"]) * float(r["G_DC"])) for r in ok) / max(1, len(ok))
        out.append((key, pn2, g_ac / g_dc if g_dc else math.nan, u_ac / den if den else math.nan,
                    len(rs), len(rs) - len(ok)))
    return out


def slopes(rows, min_points):
    """lambda_c of every stretch of one contact network: least squares of G_DC against p.

    Returns (kind, D, N >= 6, stable) -> [positive, negative, stretches], where `stable` says
    G_DC > 0 at every pressure of the stretch. A stretch with G_DC <= 0 somewhere is a network
    that approaches a mechanical instability within the stretch: the non-affine part of G, a sum
    over Hessian modes of 1/lambda, passes through a pole (G falls ever more negative, then jumps
    to large positive values at the next pressure), and a straight line through it means nothing.
    """
    by_member = collections.defaultdict(list)
    for r in rows:
        by_member[(r["kind"], int(r["D"]), int(r["N"]), int(r["seed"]))].append(r)
    result = collections.defaultdict(lambda: [0, 0, 0])
    for (kind, d, n, _), rs in by_member.items():
        rs.sort(key=lambda r: int(r["k"]))
        stretch = []
        for r in rs + [None]:
            if r is not None and stretch and r.get("network") == stretch[-1].get("network"):
                stretch.append(r)
                continue
            if len(stretch) >= min_points:
                p = [float(e["p"]) for e in stretch]
                g = [float(e["G_DC"]) for e in stretch]
                pm, gm = sum(p) / len(p), sum(g) / len(g)
                var = sum((a - pm) ** 2 for a in p)
                if var > 0:
                    lam = sum((a - pm) * (b - gm) for a, b in zip(p, g)) / var
                    res = result[(kind, d, n >= 6, min(g) > 0)]
                    res[0 if lam > 0 else 1] += 1
                    res[2] += 1
            stretch = [r] if r is not None else []
    return result


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--pbc", nargs="*", default=[])
    ap.add_argument("--min-points", type=int, default=3)
    a = ap.parse_args()
    vox = load(a.csv)
    pbc = load(a.pbc, "pbc")
    kinds = sorted({(r["kind"], int(r["D"])) for r in vox})

    fig, axes = plt.subplots(len(kinds), 2, figsize=(10, 3.6 * len(kinds)), squeeze=False)
    table = means(vox + pbc)
    for row, (kind, d) in enumerate(kinds):
        rs = [r for r in vox if r["kind"] == kind and int(r["D"]) == d]
        ax = axes[row][0]
        pts = [(float(r["A_C"]), float(r["A_G"]), float(r["pN2"])) for r in rs
               if float(r["A_C"]) > 0 and float(r["A_G"]) > 0 and float(r["pN2"]) > 0]
        sc = ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=[p[2] for p in pts], s=4,
                        norm=LogNorm(), cmap="viridis")
        fig.colorbar(sc, ax=ax, label="p N^2")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("A_C")
        ax.set_ylabel("A_G")
        ax.set_title(f"{kind}, {d}D: {len({(r['N'], r['seed']) for r in rs})} packings")
        ax = axes[row][1]
        for name, style in ((kind, "o-"), ("pbc", "k--")):
            for n in sorted({key[2] for key, *_ in table if key[0] == name and key[1] == d}):
                pts = [(pn2, ag, ac) for key, pn2, ag, ac, _, _ in table
                       if key[0] == name and key[1] == d and key[2] == n]
                if not pts:
                    continue
                lbl = f"{name} N={n}"
                ax.plot([p[0] for p in pts], [p[1] for p in pts], style, ms=3, lw=1,
                        label=lbl + " A_G")
                ax.plot([p[0] for p in pts], [p[2] for p in pts], style, ms=3, lw=1, alpha=0.5,
                        label=lbl + " A_C")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("p N^2")
        ax.set_ylabel("ensemble A_G, A_C")
        ax.legend(fontsize=5, ncol=2)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)

    print("kind D N k pN2 A_G A_C packings left_out_of_A_C")
    for key, pn2, ag, ac, count, left in table:
        print(*key, f"{pn2:.4e} {ag:.4f} {ac:.4f} {count} {left}")
    print(f"lambda_c within one contact network (stretches of >= {a.min_points} pressures):")
    for (kind, d, big, stable), (pos, neg, total) in sorted(slopes(vox + pbc, a.min_points).items()):
        where = "G_DC > 0 throughout" if stable else "G_DC <= 0 somewhere (near an instability)"
        print(f"  {kind} {d}D N{'>=' if big else '<'}6, {where}: {total} stretches, "
              f"lambda_c > 0: {pos}, < 0: {neg}")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
