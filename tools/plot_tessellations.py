#!/usr/bin/env python3
"""Anisotropy of tessellations against their voxels (the paper's Fig. 5).

Input: CSV files of examples/tessellation (any pressures, one dimension). Writes a figure of three
columns, (a) homogeneous tessellations against their voxel, (b) layered ones against the voxel
mean A((C1 + C2) / 2), (c) homogeneous ones with freed exterior vertices against their voxel, and
two rows, A_G (top) and A_C (bottom), log-log, coloured by p N^2, with the line A_tess = A_ref.
Tessellations flagged unjammed (packing/tessellate.hpp: unjammed) are left out and counted; points
with A <= 0 or NaN (A_G and A_C are undefined where G_DC <= 0, a voxel held stable by its walls,
and A_C also where B_DC <= 0) cannot be drawn on log axes and are counted in each panel's title.

It prints, per kind and p N^2: tessellations, unjammed ones, and the median and 90th percentile of
|log10(A_tess / A_ref)| for A_G and A_C, with the median relative difference |C_tess - C_ref| /
|C_ref| and the mean and median milliseconds per tessellation (assemble, relax, measure).

usage: /usr/bin/python3 tools/plot_tessellations.py OUT.png TESS.csv [TESS.csv ...]
"""
import collections
import csv
import math
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

KINDS = [("homogeneous", "(a) homogeneous", "voxel"),
         ("layers", "(b) layers", "voxel mean (C1 + C2)/2"),
         ("free_exterior", "(c) freed exterior vertices", "voxel")]


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def quantile(values, q):
    if not values:
        return math.nan
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    rows = []
    for path in sys.argv[2:]:
        rows += list(csv.DictReader(open(path)))
    if not rows:
        sys.exit("plot_tessellations.py: no rows")
    groups = collections.defaultdict(list)
    for r in rows:
        groups[(r["kind"], float(r["pN2"]))].append(r)
    print(f"{'kind':14s} {'pN2':>8s} {'tess':>6s} {'unjammed':>8s} {'med|dlogA_G|':>12s} "
          f"{'p90|dlogA_G|':>12s} {'med|dlogA_C|':>12s} {'p90|dlogA_C|':>12s} "
          f"{'med dC':>9s} {'ms mean':>8s} {'ms med':>7s}")
    for (kind, pn2), g in sorted(groups.items()):
        ok = [r for r in g if r["unjammed"] == "0"]
        dg, dc = [], []
        for r in ok:
            for a, b, out in (("A_G_tess", "A_G_ref", dg), ("A_C_tess", "A_C_ref", dc)):
                x, y = number(r[a]), number(r[b])
                if x > 0 and y > 0:
                    out.append(abs(math.log10(x / y)))
        dcs = [number(r["C_difference"]) for r in ok]
        ms = 1e3 * statistics.mean(number(r["seconds"]) for r in g)
        ms_median = 1e3 * statistics.median(number(r["seconds"]) for r in g)
        print(f"{kind:14s} {pn2:8.4f} {len(g):6d} {len(g) - len(ok):8d} {quantile(dg, 0.5):12.3e} "
              f"{quantile(dg, 0.9):12.3e} {quantile(dc, 0.5):12.3e} {quantile(dc, 0.9):12.3e} "
              f"{quantile(dcs, 0.5):9.3e} {ms:8.2f} {ms_median:7.2f}")
    fig, axes = plt.subplots(2, 3, figsize=(15, 9), constrained_layout=True)
    sc = None
    norm = LogNorm(vmin=min(float(r["pN2"]) for r in rows), vmax=max(float(r["pN2"]) for r in rows))
    for col, (kind, title, ref) in enumerate(KINDS):
        sel = [r for r in rows if r["kind"] == kind]
        loose = sum(r["unjammed"] != "0" for r in sel)
        ok = [r for r in sel if r["unjammed"] == "0"]
        for row, name in enumerate(("A_G", "A_C")):
            ax = axes[row][col]
            pts = [(number(r[name + "_ref"]), number(r[name + "_tess"]), float(r["pN2"])) for r in ok]
            good = [p for p in pts if p[0] > 0 and p[1] > 0]
            if good:
                sc = ax.scatter([p[0] for p in good], [p[1] for p in good], c=[p[2] for p in good],
                                s=6, cmap="viridis", norm=norm)
                lo = min(min(p[0], p[1]) for p in good)
                hi = max(max(p[0], p[1]) for p in good)
                ax.plot([lo, hi], [lo, hi], "k:", lw=1)
                ax.set_xscale("log")
                ax.set_yscale("log")
            ax.set_xlabel(f"{name} of the {ref}")
            ax.set_ylabel(f"{name} of the tessellation")
            left = len(pts) - len(good)
            ax.set_title(f"{title}\n{len(ok)} jammed, {loose} unjammed"
                         + (f", {left} with A <= 0 or undefined" if left else ""), fontsize=8)
    if sc is not None:
        fig.colorbar(sc, ax=axes, label="p N^2 of the voxels")
    fig.savefig(sys.argv[1], dpi=120)
    print(f"wrote {sys.argv[1]}")


if __name__ == "__main__":
    main()
