#!/usr/bin/env python3
"""Speed against error of the elastic tensor: reads the CSV of build/bench/bench_moduli, plots
relative error of C (stress definition) against time to C for every method, one panel per
(D, p), and prints, per case, linear response against the paper's protocol (gamma = 1e-9,
forward, tol 1e-14): the time ratio and both errors. Linear response appears once per
factorisation built (scheme column: simplicial, supernodal) and once as the automatic choice
("automatic:<used>"), which the ratio uses. The last columns count the paper's FIRE steps (all
strains) and the cost of linear response in energy-gradient evaluations of the same packing, in
brackets without the factorisation: 100x needs linear response below 1/100 of the FIRE steps.

usage: /usr/bin/python3 tools/plot_moduli_bench.py BENCH.csv OUT.png
"""
import collections
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def in_gradients(lin):
    """Linear response, and its part outside the factorisation, in units of one energy-gradient
    evaluation of the same packing (a FIRE step costs about one)."""
    g = float(lin.get("gradient_seconds") or 0)
    if g <= 0:
        return "-"
    t, f = float(lin["seconds"]), float(lin.get("factor_seconds") or 0)
    return f"{t / g:.0f} ({(t - f) / g:.0f})"


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    if not rows:
        sys.exit("plot_moduli_bench: no rows")
    cases = collections.defaultdict(list)
    for r in rows:
        cases[(int(r["D"]), float(r["p"]))].append(r)
    keys = sorted(cases)
    dims = sorted({k[0] for k in keys})
    ps = sorted({k[1] for k in keys})
    fig, axes = plt.subplots(len(dims), len(ps), figsize=(4.2 * len(ps), 3.6 * len(dims)),
                             squeeze=False)
    markers = {64: "o", 256: "s", 1024: "^", 4096: "D"}
    print("| D | N | p | rattlers | simplicial s | supernodal s | automatic (used) | linear error | "
          "paper protocol s | paper error | best finite error (gamma, scheme) | "
          "time ratio paper/automatic | paper: FIRE steps | linear in gradient evaluations "
          "(outside the factorisation) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (d, p) in keys:
        ax = axes[dims.index(d)][ps.index(p)]
        by_n = collections.defaultdict(list)
        for r in cases[(d, p)]:
            by_n[int(r["N"])].append(r)
        for n, rs in sorted(by_n.items()):
            mk = markers.get(n, "x")
            for r in rs:
                t, e = float(r["seconds"]), max(float(r["err_stress"]), 1e-17)
                if r["method"] == "linear":
                    if r["scheme"] == "supernodal":
                        ax.loglog(t, e, mk, color="C1", ms=7)
                    elif r["scheme"] == "simplicial":
                        ax.loglog(t, e, mk, color="C3", ms=7)
                else:
                    col = "C0" if r["scheme"] == "forward" else "C2"
                    ax.loglog(t, e, mk, color=col, ms=5, alpha=0.8)
                    if float(r["gamma"]) == 1e-9 and r["scheme"] == "forward":
                        ax.loglog(t, e, mk, mfc="none", mec="k", ms=9)
            lins = {r["scheme"]: r for r in rs if r["method"] == "linear"}
            lin = [r for k, r in lins.items() if k.startswith("automatic")][0]
            used = lin["scheme"].split(":")[1]

            def secs(k):
                return f'{float(lins[k]["seconds"]):.2e}' if k in lins else "-"
            paper = [r for r in rs if r["method"] == "finite" and float(r["gamma"]) == 1e-9
                     and r["scheme"] == "forward" and float(r["tol"]) == 1e-14]
            fin = [r for r in rs if r["method"] == "finite"]
            best = min(fin, key=lambda r: float(r["err_stress"])) if fin else None
            if paper:
                pr = paper[0]
                print(f'| {d} | {n} | {p:.0e} | {lin["rattlers"]} | {secs("simplicial")} | '
                      f'{secs("supernodal")} | {used} | '
                      f'{float(lin["err_stress"]):.1e} | {float(pr["seconds"]):.3g} | '
                      f'{float(pr["err_stress"]):.1e} | {float(best["err_stress"]):.1e} '
                      f'({float(best["gamma"]):.0e}, {best["scheme"]}) | '
                      f'{float(pr["seconds"]) / float(lin["seconds"]):.0f}x | '
                      f'{pr["iterations"]} | {in_gradients(lin)} |')
            else:  # MODE linear: the factorisations alone
                print(f'| {d} | {n} | {p:.0e} | {lin["rattlers"]} | {secs("simplicial")} | '
                      f'{secs("supernodal")} | {used} | {float(lin["err_stress"]):.1e} '
                      f'| - | - | - | - | - | {in_gradients(lin)} |')
        ax.set_title(f"{d}D, p = {p:.0e}")
        ax.set_xlabel("time to C [s]")
        ax.set_ylabel("relative error of C (stress def.)")
    handles = [plt.Line2D([], [], ls="", marker="o", color="C3", label="linear, simplicial"),
               plt.Line2D([], [], ls="", marker="o", color="C1", label="linear, supernodal"),
               plt.Line2D([], [], ls="", marker="o", color="C0", label="finite, forward"),
               plt.Line2D([], [], ls="", marker="o", color="C2", label="finite, central"),
               plt.Line2D([], [], ls="", marker="o", mfc="none", mec="k",
                          label="paper: gamma 1e-9, forward")]
    handles += [plt.Line2D([], [], ls="", marker=m, color="gray", label=f"N={n}")
                for n, m in markers.items() if any(int(r["N"]) == n for r in rows)]
    axes[0][0].legend(handles=handles, fontsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    print("wrote", sys.argv[2])


if __name__ == "__main__":
    main()
