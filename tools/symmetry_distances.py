#!/usr/bin/env python3
"""How far from isotropy and from cubic symmetry are packings, against p N^2 (issue 34,
docs/ANISOTROPY.md "Distances of packings to the symmetry classes")? For periodic packings, for
single FIX voxels of cubic shape and for 2^D tessellations of such voxels, the relative distances
|C - C_class| / |C| of their modulus tensors to the closest isotropic and cubic tensors
(granvox.elastic_analysis), binned in p N^2 (N: the grains of one voxel for a tessellation).

usage: PYTHONPATH=build/python /usr/bin/python3 tools/symmetry_distances.py [OUT.png]
           [--dim 3] [--ns 16,32] [--seeds 6] [--pressures 12] [--pmin 1e-6] [--pmax 1e-2]
           [--boundaries pbc,fix,tessellation] [--json OUT.json]

Each seed is jammed at pmin (fast protocol) and compressed through `pressures` log-spaced
pressures to pmax (granvox.jam's sweep); C is measured by linear response at each. Per boundary
and bin of p N^2 (half decades): the median distance to isotropy (the relative size of C's
anisotropic part), to cubic symmetry, and their ratio (the share of the anisotropic part that is
not cubic; 1 for a tensor with no cubic part at all beyond isotropy, 0 for a cubic one). Packings
whose C is not positive definite count like the others (distances need no stability).

"tessellation" takes the FIX voxels of 2^D seeds at a time (seeds 1..2^D, then the next 2^D; a
group with a seed that fails is left out) and, at each pressure of their sweeps, measures three
tensors: the heterogeneous tessellation of the group (voxel v holds the group's v-th packing;
granvox.tessellate, exterior held, interior vertices free), the homogeneous tessellation of the
group's first packing (a "cubic crystal" whose basis is one disordered voxel), and the mean C of
the group's voxels (C_reference: what the tessellation would be if its voxels did not interact),
as boundaries "tess_hetero", "tess_homog" and "voxel_mean". Tessellations that unjam
(granvox.tessellate's unjammed flag) are left out and counted.
"""
import argparse
import json
import math
import os
import sys
import tempfile

import numpy as np

import granvox


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", nargs="?")
    ap.add_argument("--dim", type=int, default=3, choices=[2, 3])
    ap.add_argument("--ns", default="16,32")
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--pressures", type=int, default=12)
    ap.add_argument("--pmin", type=float, default=1e-6)
    ap.add_argument("--pmax", type=float, default=1e-2)
    ap.add_argument("--boundaries", default="pbc,fix")
    ap.add_argument("--json")
    args = ap.parse_args()
    ns = [int(n) for n in args.ns.split(",")]
    cubic = "cubic" if args.dim == 3 else "square"
    rows = []
    names = []
    for boundary in args.boundaries.split(","):
        if boundary == "tessellation":
            names += ["tess_hetero", "tess_homog", "voxel_mean"]
            for n in ns:
                rows += tessellation_rows(args, n, cubic)
            continue
        names.append(boundary)
        for n in ns:
            for seed in range(1, args.seeds + 1):
                try:
                    sweep = granvox.jam(dim=args.dim, n=n, pressure=args.pmin, seed=seed,
                                        boundary=boundary, sweep=args.pressures,
                                        sweep_max=args.pmax)
                except RuntimeError as e:  # a seed that does not jam: said, and left out
                    print(f"{boundary} N={n} seed {seed}: {e}", file=sys.stderr)
                    continue
                for p in sweep:
                    rows.append(distances(boundary, n, seed, p.pressure() * n * n,
                                          p.moduli()["C_stress"], cubic))
    edges = 10.0 ** np.arange(-4, 3.01, 0.5)
    print(f"{args.dim}D, N = {args.ns}, {args.seeds} seeds, {args.pressures} pressures "
          f"{args.pmin:g} ... {args.pmax:g}")
    print(f"{'boundary':8} {'p N^2':>12} {'count':>5} {'d_isotropic':>12} {'d_' + cubic:>12} "
          f"{'ratio':>7} {'pos. def.':>9}")
    table = []
    for boundary in names:
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = [r for r in rows if r["boundary"] == boundary and lo <= r["pN2"] < hi]
            if not sel:
                continue
            di = np.median([r["isotropic"] for r in sel])
            dc = np.median([r["cubic"] for r in sel])
            ratio = np.median([r["cubic"] / r["isotropic"] for r in sel])
            pd = np.mean([r["positive_definite"] for r in sel])
            table.append({"boundary": boundary, "pN2_lo": lo, "pN2_hi": hi, "count": len(sel),
                          "isotropic": di, "cubic": dc, "ratio": ratio, "positive_definite": pd})
            print(f"{boundary:8} {math.sqrt(lo * hi):12.3g} {len(sel):5d} {di:12.4f} {dc:12.4f} "
                  f"{ratio:7.3f} {pd:9.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"dim": args.dim, "rows": rows, "table": table}, f, indent=1)
    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
        for boundary, colour in zip(names, ["C0", "C3", "C2", "C1", "C4"]):
            t = [r for r in table if r["boundary"] == boundary]
            x = [math.sqrt(r["pN2_lo"] * r["pN2_hi"]) for r in t]
            axes[0].loglog(x, [r["isotropic"] for r in t], "o-", color=colour,
                           label=f"{boundary}: to isotropic")
            axes[0].loglog(x, [r["cubic"] for r in t], "s--", color=colour,
                           label=f"{boundary}: to {cubic}")
            axes[1].semilogx(x, [r["ratio"] for r in t], "o-", color=colour, label=boundary)
        axes[0].set_xlabel("p N^2")
        axes[0].set_ylabel("median |C - C_class| / |C|")
        axes[0].legend(fontsize=8)
        axes[1].set_xlabel("p N^2")
        axes[1].set_ylabel(f"median d_{cubic} / d_isotropic")
        axes[1].legend(fontsize=8)
        fig.suptitle(f"{args.dim}D packings, N = {args.ns}, {args.seeds} seeds each")
        fig.tight_layout()
        fig.savefig(args.out, dpi=110)
        print(f"wrote {args.out}")


def distances(boundary, n, seed, pn2, C, cubic):
    a = granvox.elastic_analysis((C + C.T) / 2)
    return {"boundary": boundary, "n": n, "seed": seed, "pN2": pn2,
            "isotropic": a["distance_isotropic"], "cubic": a["distance_" + cubic],
            "positive_definite": bool(a["positive_definite"])}


def tessellation_rows(args, n, cubic):
    """The rows of the tessellations of N = n voxels (see the module's text)."""
    voxels = 2 ** args.dim
    rows = []
    unjammed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for group in range(args.seeds // voxels):
            seeds = range(group * voxels + 1, (group + 1) * voxels + 1)
            files, sweeps = [], []
            try:
                for seed in seeds:
                    files.append(os.path.join(tmp, f"n{n}_s{seed}.h5"))
                    sweeps.append(granvox.jam(dim=args.dim, n=n, pressure=args.pmin, seed=seed,
                                              boundary="fix", sweep=args.pressures,
                                              sweep_max=args.pmax, out=files[-1]))
            except RuntimeError as e:
                print(f"tessellation N={n} seeds {seeds[0]}-{seeds[-1]}: {e}", file=sys.stderr)
                continue
            k = args.pressures  # packings per file: library index = file * k + pressure
            for j in range(k):
                # p N^2 of the first voxel (homogeneous), of the voxels' mean (heterogeneous)
                first = sweeps[0][j].pressure() * n * n
                mean = np.mean([s[j].pressure() for s in sweeps]) * n * n
                for name, assign, pn2 in (("tess_hetero", [v * k + j for v in range(voxels)], mean),
                                          ("tess_homog", [j] * voxels, first)):
                    r = granvox.tessellate(files, n=2, dim=args.dim, assign=assign)
                    if r["unjammed"]:
                        unjammed += 1
                        continue
                    rows.append(distances(name, n, seeds[0], pn2, np.array(r["moduli"]["C"]),
                                          cubic))
                    if name == "tess_hetero":
                        rows.append(distances("voxel_mean", n, seeds[0], pn2,
                                              np.array(r["C_reference"]), cubic))
    if unjammed:
        print(f"tessellation N={n}: {unjammed} tessellations unjammed, left out", file=sys.stderr)
    return rows


if __name__ == "__main__":
    main()
