#!/usr/bin/env python3
"""Ensemble means of the anisotropy of periodic packings against p N^2 (the paper's Fig. 2c).

Input: CSV files written by examples/pbc_ensemble (one line per packing and pressure). For every
(D, N, pressure index) the ensemble means are taken as in the paper (docs/PHYSICS.md section 5):
A_G = <G_AC> / <G_DC>, A_C = <U_AC> / <sqrt(B_DC G_DC)>; packings without A_C_defined
(G_DC <= 0 or B_DC <= 0: unstable or boundary-stabilised states) are left out of the A_C
denominator only, and counted.
Prints a table, the log-log slope of the tail (p N^2 above --tail) for each D, the scaling of the
mean moduli <G_DC> ~ p^a and <B_DC> ~ p^b over the same range per N (Goodrich et al., PRE 90,
022138: a -> 1/2, b -> 0 for harmonic contacts at large p N^2), and writes the figure.

usage: /usr/bin/python3 tools/plot_ensemble.py OUT.png FILE.csv [FILE.csv ...] [--tail 10]
"""
import argparse
import collections
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(paths):
    rows = []
    for path in paths:
        with open(path) as f:
            for r in csv.DictReader(f):
                rows.append(r)
    if not rows:
        sys.exit("plot_ensemble: no data rows in " + ", ".join(paths))
    return rows


def ensemble(rows):
    groups = collections.defaultdict(list)
    for r in rows:
        groups[(int(r["D"]), int(r["N"]), int(r["k"]))].append(r)
    out = []
    for (d, n, k), rs in sorted(groups.items()):
        gdc = [float(r["G_DC"]) for r in rs]
        gac = [float(r["G_AC"]) for r in rs]
        uac = [float(r["U_AC"]) for r in rs]
        bg = [float(r["B_DC"]) * float(r["G_DC"]) for r in rs]
        pn2 = sum(float(r["pN2"]) for r in rs) / len(rs)
        mg = sum(gdc) / len(gdc)
        ag = (sum(gac) / len(gac)) / mg if mg != 0 else float("nan")
        # A_C_defined: G_DC > 0 and B_DC > 0 (tensor/anisotropy.hpp)
        ok = [i for i, r in enumerate(rs) if float(r["G_DC"]) > 0 and float(r["B_DC"]) > 0]
        ac = (
            (sum(uac) / len(uac)) / (sum(math.sqrt(bg[i]) for i in ok) / len(ok))
            if ok
            else float("nan")
        )
        neg = sum(float(r["min_eig_C"]) < 0 for r in rs)
        out.append(dict(D=d, N=n, k=k, pN2=pn2, A_G=ag, A_C=ac, count=len(rs),
                        excluded=len(rs) - len(ok), negative=neg,
                        p=sum(float(r["p"]) for r in rs) / len(rs), G=mg,
                        B=sum(float(r["B_DC"]) for r in rs) / len(rs)))
    return out


def slope(points):
    pts = [(math.log10(x), math.log10(y)) for x, y in points if x > 0 and y > 0]
    if len(pts) < 3:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--tail", type=float, default=10.0, help="p N^2 above which to fit the tail")
    a = ap.parse_args()
    ens = ensemble(load(a.csv))
    dims = sorted({e["D"] for e in ens})
    fig, axes = plt.subplots(len(dims), 2, figsize=(10, 4 * len(dims)), squeeze=False)
    print("D N k pN2 A_G A_C packings excluded_from_A_C negative_eig_C")
    for e in ens:
        print(f'{e["D"]} {e["N"]} {e["k"]} {e["pN2"]:.4g} {e["A_G"]:.4g} {e["A_C"]:.4g} '
              f'{e["count"]} {e["excluded"]} {e["negative"]}')
    for row, d in enumerate(dims):
        for col, key in enumerate(("A_G", "A_C")):
            ax = axes[row][col]
            for n in sorted({e["N"] for e in ens if e["D"] == d}):
                pts = [(e["pN2"], e[key]) for e in ens if e["D"] == d and e["N"] == n]
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", ms=3, label=f"N={n}")
            tail = [(e["pN2"], e[key]) for e in ens if e["D"] == d and e["pN2"] > a.tail]
            s = slope(tail)
            print(f"D={d} {key}: tail slope (p N^2 > {a.tail:g}) = {s:.3f} over {len(tail)} points")
            if tail:
                x0 = min(p[0] for p in tail)
                y0 = max(p[1] for p in tail if p[0] == x0)
                xs = [x0, max(p[0] for p in tail)]
                ax.loglog(xs, [y0 * (x / x0) ** -0.2 for x in xs], "k--", label="slope -0.2")
            ax.set_xlabel("p N^2")
            ax.set_ylabel(f"<{key}>")
            ax.set_title(f"{d}D PBC: <{key}>, tail slope {s:.2f}", fontsize=10)
            ax.legend(fontsize=7)
    for d in dims:
        for n in sorted({e["N"] for e in ens if e["D"] == d}):
            sel = [e for e in ens if e["D"] == d and e["N"] == n and e["pN2"] > a.tail and e["G"] > 0]
            if len(sel) >= 3:
                sg = slope([(e["p"], e["G"]) for e in sel])
                sb = slope([(e["p"], e["B"]) for e in sel])
                print(f"D={d} N={n}: <G_DC> ~ p^{sg:.3f}, <B_DC> ~ p^{sb:.3f} "
                      f"(p N^2 > {a.tail:g}, {len(sel)} pressures)")
    fig.suptitle("C by linear response, stress definition, paper convention", fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
