#!/usr/bin/python3
"""Figure and numbers of the crystal spring networks (paper Fig. 2a's red triangles, Appendix D)
from the report of `granvox crystal-networks --json`.

Usage:
    granvox crystal-networks --json > networks.json
    /usr/bin/python3 tools/plot_crystal_networks.py networks.json [--png FILE] [--pressure P]

Left: A_G against A_C of the cubic crystals' DFT tensors (gray squares) and of their networks at
target pressure P (default: the report's first), rigid networks as red triangles; the others have no C (floppy,
unstable) or one that is not positive definite (no shear rigidity: A_G divides by a G_DC near
zero) and are left out; values below 1e-4 (an exactly isotropic network, Ga
mp-569423, has A ~ 1e-15) are drawn at 1e-4. Right: the network's A_G against the same crystal's DFT
A_G, crystal by crystal, with the diagonal. Prints the counts, the means of both over the same
crystals and Spearman's and Pearson's correlation between network and DFT values (scipy),
the number of distinct A_G values among the rigid networks (to 4 digits) and the largest relative
difference of C between this report and a second one (--compare, e.g. --copies 3).
"""

import argparse
import json
import sys

import numpy as np


def correlations(a, b):
    """Pearson's and Spearman's correlation (scipy.stats); NaN for fewer than 3 pairs."""
    if len(a) < 3:
        return float("nan"), float("nan")
    from scipy import stats
    return float(stats.pearsonr(a, b)[0]), float(stats.spearmanr(a, b)[0])


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report", help="granvox crystal-networks --json output")
    parser.add_argument("--png", default="", help="write the figure here")
    parser.add_argument("--pressure", type=float, default=None,
                        help="target pressure to plot (default: the report's first)")
    parser.add_argument("--compare", default="",
                        help="a second report of the same crystals: the largest difference of C")
    args = parser.parse_args(argv)
    with open(args.report) as f:
        rep = json.load(f)
    pressures = rep["pressures"]
    q = 0 if args.pressure is None else pressures.index(args.pressure)
    rows = []
    for n in rep["networks"]:
        s = n["at"][q]
        if not s["relaxed"] or "dft" not in n:
            continue
        rows.append((n["verdict"], s["relaxed_moduli"]["A_G"], s["relaxed_moduli"]["A_C"],
                     n["dft"]["A_G"], n["dft"]["A_C"], s["definite"] and s["negative_pivots"] == 0))
    print(f"{len(rep['networks'])} networks ({rep['bonds']} bonds, {rep['stiffness']} stiffness), "
          f"p = {pressures[q]:g}; verdicts {rep['summary']['verdicts']}")
    sel = [r for r in rows if r[0] == "rigid"]
    if sel:
        a = np.array([r[1:5] for r in sel], dtype=float)
        pg, sg = correlations(a[:, 0], a[:, 2])
        pc, sc = correlations(a[:, 1], a[:, 3])
        print(f"rigid n = {len(sel):3d}: network A_G {a[:, 0].mean():.4f} +- {a[:, 0].std():.4f}"
              f", A_C {a[:, 1].mean():.4f} +- {a[:, 1].std():.4f}; DFT A_G {a[:, 2].mean():.4f} +- "
              f"{a[:, 2].std():.4f}, A_C {a[:, 3].mean():.4f} +- {a[:, 3].std():.4f}; network vs DFT "
              f"A_G Pearson {pg:.3f} Spearman {sg:.3f}, A_C Pearson {pc:.3f} Spearman {sc:.3f}; "
              f"{len(np.unique(np.round(a[:, 0], 4)))} distinct A_G values")
    if args.compare:
        with open(args.compare) as f:
            other = {n["material_id"]: n for n in json.load(f)["networks"]}
        worst, both, changed = 0.0, 0, []
        for n in rep["networks"]:
            m = other.get(n["material_id"])
            if m is None:
                continue
            if m["verdict"] != n["verdict"]:
                changed.append(f"{n['formula']} {n['verdict']} -> {m['verdict']}")
            if n["verdict"] == m["verdict"] == "rigid":
                both += 1
                for s, t in zip(n["at"], m["at"]):
                    if s["definite"] and t["definite"]:
                        c, d = np.array(s["C"], dtype=float), np.array(t["C"], dtype=float)
                        worst = max(worst, np.abs(c - d).max() / np.abs(c).max())
        print(f"against {args.compare}: {both} rigid in both, largest relative difference of C "
              f"{worst:.2e}; verdicts changed: {len(changed)} ({', '.join(changed)})")
    if not args.png:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    floor = 1e-4  # values below (an exactly isotropic network: A ~ 1e-15) are drawn at the floor
    rows = [(r[0], *[max(v, floor) if v is not None else float("nan") for v in r[1:5]], r[5])
            for r in rows]
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4.4))
    dft = np.array([[r[4], r[3]] for r in rows], dtype=float)
    left.scatter(dft[:, 0], dft[:, 1], marker="s", s=12, c="0.6", label="DFT (cubic crystals)")
    rigid = np.array([[r[2], r[1]] for r in rows if r[0] == "rigid"], dtype=float)
    if len(rigid):
        left.scatter(rigid[:, 0], rigid[:, 1], marker="^", s=18, c="tab:red",
                     label=f"rigid networks ({len(rigid)})")
    left.set_xlabel("$A_C$")
    left.set_ylabel("$A_G$")
    left.set_xscale("log")
    left.set_yscale("log")
    left.legend(fontsize=8)
    left.set_title(f"crystal spring networks, p = {pressures[q]:g} (A < 1e-4 drawn at 1e-4)",
                   fontsize=9)
    both = np.array([[r[3], r[1]] for r in rows if r[0] == "rigid"], dtype=float)
    right.scatter(both[:, 0], both[:, 1], marker="^", s=14, c="tab:red")
    lim = [floor, max(both.max(), 1)]
    right.plot(lim, lim, "k:", lw=1)
    right.set_xscale("log")
    right.set_yscale("log")
    right.set_xlabel("$A_G$ of the DFT tensor")
    right.set_ylabel("$A_G$ of the network")
    right.set_title("crystal by crystal (rigid networks)")
    fig.tight_layout()
    fig.savefig(args.png, dpi=120)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main(sys.argv[1:])
