#!/usr/bin/env python3
"""Jam packings, measure their elastic modulus tensor C by both methods, and plot A_G against
A_C (the paper's Fig. 2a plane), in 2D or 3D, from Python.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/jam_and_moduli.py \
        --dim 3 --n 64 --pressure 1e-4 --seeds 8 --plot out/AG_AC_3d.png

For each seed: jam a bidisperse packing in a periodic cell to the target pressure (the fast
protocol), then measure C by exact linear response and by the paper's finite strains (strain by
1e-9, relax to max force 1e-14, difference the stress). Prints one line per packing with both
A_G, A_C and the relative difference of the two C; then, for each measure, the count of packings
where it is defined (A_G needs G_DC > 0, A_C also B_DC > 0: near jamming a packing can have a mean
shear response of the wrong sign), their mean and median, and the paper's ensemble ratio
<G_AC>/<G_DC> over every packing. The plot shows the packings in the A_G-A_C plane, one marker per
method (they lie on top of each other), and says how many it leaves out and why.
"""
import argparse
import sys

import numpy as np

import granvox


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--n", type=int, default=64, help="grains (even)")
    ap.add_argument("--pressure", type=float, default=1e-4)
    ap.add_argument("--seeds", type=int, default=8, help="packings, seeds 1 .. K")
    ap.add_argument("--plot", help="PNG of A_G against A_C")
    args = ap.parse_args()

    rows = []
    print(f"# {args.dim}D, N = {args.n}, p = {args.pressure:g}")
    print("# seed   A_G linear   A_C linear   A_G finite   A_C finite   |C_f - C_l|/|C_l|")
    for seed in range(1, args.seeds + 1):
        # 1. A jammed packing: granvox.Packing, its positions an (N, D) view of its state.
        p = granvox.jam(dim=args.dim, n=args.n, pressure=args.pressure, seed=seed,
                        protocol="fast")
        # 2. C by both methods: dicts of the fields `granvox moduli --json` prints.
        lin = p.moduli(method="linear")
        fin = p.moduli(method="finite", step=1e-9)
        diff = np.linalg.norm(fin["C_stress"] - lin["C_stress"]) / np.linalg.norm(lin["C_stress"])
        # An undefined measure is NaN (None in the JSON) with its flag A_G_defined, A_C_defined.
        rows.append((lin["A_G"], lin["A_C"], fin["A_G"], fin["A_C"], diff, lin["G_AC"],
                     lin["G_DC"]))
        print(f"{seed:6d} {lin['A_G']:12.6f} {lin['A_C']:12.6f} {fin['A_G']:12.6f} "
              f"{fin['A_C']:12.6f} {diff:16.3e}")
    r = np.array(rows, dtype=float)
    for k, name in enumerate(["A_G", "A_C"]):
        v = r[:, k][np.isfinite(r[:, k])]
        stats = (f"mean {v.mean():.4f}, median {np.median(v):.4f}" if v.size else "no values")
        print(f"# {name}: defined for {v.size} of {len(r)} packings; {stats} (linear response)")
    print(f"# ensemble A_G = <G_AC>/<G_DC> over all {len(r)} = {r[:, 5].mean() / r[:, 6].mean():.4f}"
          f"; largest |C_f - C_l|/|C_l| = {r[:, 4].max():.2e}")

    # 3. The A_G-A_C plane.
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(4.5, 4))
        ax.plot(r[:, 0], r[:, 1], "o", mfc="none", label="linear response")
        ax.plot(r[:, 2], r[:, 3], "x", label="finite strain")
        ax.set_xlabel("$A_G$")
        ax.set_ylabel("$A_C$")
        left = int(np.sum(~(np.isfinite(r[:, 0]) & np.isfinite(r[:, 1]))))
        title = f"{args.dim}D, N = {args.n}, p = {args.pressure:g}"
        if left:
            title += f"\n{left} of {len(r)} not shown: A_G or A_C undefined (G_DC or B_DC <= 0)"
        ax.set_title(title, fontsize=9)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"# plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
