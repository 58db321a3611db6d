#!/usr/bin/env python3
"""First contact changes against the number of grains (the paper's Fig. 3b,c) and their fits.

Input: CSV files of examples/rearrangements (boundaries pbc, fix, tess, tess-held; any D). Writes a
figure with one row per dimension: the smallest pressure increment dp_b that changes the contacts
(left), the smallest simple shear dgamma_b at fixed volume (middle) and with the pressure held
(right), against the total number of grains N. Points: the geometric mean over the packings of each
boundary and N, error bars its standard error in log10; lines: the least-squares power law over
every packing of a boundary, its exponent with its standard error in the legend (the paper: -2 for
dp_b and -1 for dgamma_b, PBC and FIX alike). Tessellations (2^D voxels of N / 2^D grains) are
drawn at their total N.

It prints the same numbers as a table, and per boundary and N the fraction of fixed-volume shears
whose first change is an unjamming (the pressure at dgamma_b below p_t / 100: simple shear holds
the volume, and an anisotropic packing near jamming can lose every contact at once).

usage: /usr/bin/python3 tools/plot_rearrangements.py OUT.png RUN.csv [RUN.csv ...]
"""
import argparse
import collections
import csv
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TESTS = [("dp_b", r"$\Delta p_b$"), ("dgamma_b", r"$\Delta\gamma_b$, fixed volume"),
         ("dgamma_b_held_p", r"$\Delta\gamma_b$, fixed pressure")]
STYLE = {"pbc": ("black", "o", "PBC"), "fix": ("tab:blue", "s", "FIX cubic"),
         "tess": ("tab:red", "^", "tessellation"),
         "tess-held": ("tab:orange", "v", "tessellation, all vertices held")}


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v


def fit(xs, ys):
    """Least-squares slope and intercept of ys against xs, and the slope's standard error."""
    m = len(xs)
    if m < 3:
        return math.nan, math.nan, math.nan
    mx, my = sum(xs) / m, sum(ys) / m
    sxx = sum((x - mx) ** 2 for x in xs)
    if sxx <= 0:
        return math.nan, math.nan, math.nan
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    rss = sum((y - my - slope * (x - mx)) ** 2 for x, y in zip(xs, ys))
    return slope, my - slope * mx, math.sqrt(rss / (m - 2) / sxx)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    rows = []
    for path in a.runs:
        with open(path) as f:
            rows.extend(csv.DictReader(f))
    if not rows:
        raise SystemExit("plot_rearrangements.py: no packings in " + " ".join(a.runs))
    dims = sorted({int(r["D"]) for r in rows}, reverse=True)
    pt = sorted(number(r["pressure"]) for r in rows)[len(rows) // 2]
    fig, axes = plt.subplots(len(dims), 3, figsize=(13, 4.2 * len(dims)), squeeze=False)
    print("D boundary test N packings changed mean_log10 se_log10 unjammed_fraction")
    for row, d in enumerate(dims):
        for col, (test, label) in enumerate(TESTS):
            ax = axes[row][col]
            for boundary, (color, marker, name) in STYLE.items():
                sel = [r for r in rows if int(r["D"]) == d and r["boundary"] == boundary]
                if not sel:
                    continue
                by_n = collections.defaultdict(list)
                xs, ys = [], []
                for r in sel:
                    v = number(r.get(test))
                    n = int(r["N"])
                    by_n[n].append(r)
                    if v > 0:
                        xs.append(math.log10(n))
                        ys.append(math.log10(v))
                ns, means, errs = [], [], []
                for n in sorted(by_n):
                    vals = [math.log10(number(r[test])) for r in by_n[n] if number(r[test]) > 0]
                    unjam = ""
                    if test == "dgamma_b":
                        low = [r for r in by_n[n] if number(r["pressure_at_dgamma_b"])
                               < number(r["pressure"]) / 100]
                        unjam = "%.2f" % (len(low) / len(by_n[n]))
                    if not vals:
                        print(d, boundary, test, n, len(by_n[n]), 0, "nan nan", unjam)
                        continue
                    mean = sum(vals) / len(vals)
                    se = (math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1)
                                    / len(vals)) if len(vals) > 1 else 0.0)
                    print(d, boundary, test, n, len(by_n[n]), len(vals), "%.3f %.3f" % (mean, se),
                          unjam)
                    ns.append(n)
                    means.append(10 ** mean)
                    errs.append((10 ** mean - 10 ** (mean - se), 10 ** (mean + se) - 10 ** mean))
                slope, icpt, se = fit(xs, ys)
                print(d, boundary, test, "fit", "slope %.3f +- %.3f" % (slope, se))
                text = name if math.isnan(slope) else "%s: $N^{%.2f \\pm %.2f}$" % (name, slope,
                                                                                     se)
                ax.errorbar(ns, means, yerr=list(zip(*errs)) if errs else None, color=color,
                            marker=marker, ls="none", capsize=3, label=text)
                if not math.isnan(slope):
                    lo, hi = min(xs), max(xs)
                    ax.plot([10 ** lo, 10 ** hi], [10 ** (icpt + slope * lo),
                                                   10 ** (icpt + slope * hi)], color=color,
                            lw=1)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("$N$")
            ax.set_ylabel(label)
            ax.set_title("%dD, $p_t$ = %.1e" % (d, pt) if col == 0 else "%dD" % d)
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
