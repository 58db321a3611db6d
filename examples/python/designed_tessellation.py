#!/usr/bin/env python3
"""A library of voxel packings, tessellations of it and a designed one, from Python: the
workflows of `granvox tessellate` and `granvox design` (the same library code, the same numbers).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/designed_tessellation.py \
        --dim 3 --voxels 4 --out-dir out/design

1. The library: FIX voxels of 12 grains jammed at pN^2 = 1 (the paper's 2x2x2 tessellations
   use N_i = 12), one file per seed.
2. Each packing tessellated homogeneously (every voxel a copy of it, the exterior held): the
   tessellation's C equals its voxel's (PHYSICS.md section 2: exact, C_difference at round-off).
3. Layered tessellations of two packings: C_tess against the mean of the voxels' C (C_ref).
4. The design search for the largest A_G over all assignments of the library to the 2^D voxels:
   never worse than the best homogeneous tessellation. The best design is stored and read back.

Prints one line per tessellation and the design's summary.
"""
import argparse
import os

import granvox


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dim", type=int, default=3)
    ap.add_argument("--voxels", type=int, default=4, help="library packings (seeds 1 .. K)")
    ap.add_argument("--out-dir", default=".", help="where the library and the design go")
    args = ap.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    grains = 12
    pressure = 1.0 / grains ** 2  # pN^2 = 1

    # 1. The library: one FIX voxel file per seed (granvox.jam writes what `granvox jam` writes).
    library = []
    for seed in range(1, args.voxels + 1):
        path = os.path.join(args.out_dir, f"voxel{args.dim}d_{seed}.h5")
        granvox.jam(dim=args.dim, n=grains, pressure=pressure, protocol="fast",
                    boundary="fix", minimizer="newton", seed=seed, out=path, force=True)
        library.append(path)

    # 2. and 3. Tessellations: homogeneous ones (one per packing) and layers of neighbours.
    print(f"# {args.dim}D, 2^{args.dim} voxels of {grains} grains, library of {len(library)}")
    print("# assignment       A_G tess    A_G ref     |C_tess - C_ref|/|C_ref|  unjammed")
    tilings = [("homogeneous", [k]) for k in range(len(library))]
    tilings += [("layers", [k, k + 1]) for k in range(len(library) - 1)]
    for assign, pick in tilings:
        t = granvox.tessellate(library, n=2, assign=assign, pick=pick)
        a = granvox.anisotropy(t["moduli"]["C_stress"], convention="paper")
        label = f"{assign} {','.join(map(str, pick))}"
        print(f"  {label:16s} {a['A_G']:10.4f}  {t['A_G_reference']:10.4f}  "
              f"{t['C_difference']:12.3e}            {t['unjammed']}")

    # 4. The design search (small: a quick surrogate search and a short refinement).
    best = os.path.join(args.out_dir, f"design{args.dim}d.h5")
    d = granvox.design(library, n=2, objective="A_G", population=16, generations=20,
                       refine_population=4, refine_generations=2, candidates=2, sample=4,
                       exhaustive=0, out=best, force=True)
    print(f"# design: best A_G {d['best_score']:.4f} with assignment "
          f"{list(d['best_assignment'])}; best homogeneous {d['homogeneous_score']:.4f}; "
          f"{d['simulations']} simulations")
    p = granvox.read_packing(best, group="tessellation")
    print(f"# stored: {best}, {p.n} grains, {p.dim}D")


if __name__ == "__main__":
    main()
