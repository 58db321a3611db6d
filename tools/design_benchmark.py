#!/usr/bin/env python3
"""How often does `granvox design` find the true optimum (issue 35, docs/BENCHMARKS.md "Design
search")? On libraries small enough to enumerate, every assignment is simulated once
(granvox.design with `exhaustive`), which gives the true optimum and the score of every
assignment; then the genetic search (exhaustive=0, its default settings otherwise) runs from
`seeds` seeds, and each seed's design is ranked among all assignments (rank 1: the optimum) with
its gap to the optimum, its simulations and its time. A library too large to enumerate (3D, 50
packings: 50^8 assignments) reports the spread of the seeds' designs instead.

usage: PYTHONPATH=build/python /usr/bin/python3 tools/design_benchmark.py [--seeds 20]
           [--cases 2d-2x2-L6,2d-3x3-L2,3d-L3-held,3d-L3-freed,3d-L50] [--goals A_G,A_C]
           [--json OUT.json] [--work DIR]

Libraries: FIX cubic voxels of 12 grains at p N^2 = 1 (fast protocol, damped Newton), seeds
1 .. L; the tessellation's interior vertices free, the exterior held or 6 exterior vertices
freed (free_seed 1).
"""
import argparse
import json
import os
import statistics
import tempfile
import time

import granvox

CASES = {
    "2d-2x2-L6": dict(dim=2, n=2, L=6, free=0),
    "2d-3x3-L2": dict(dim=2, n=3, L=2, free=0),
    "3d-L3-held": dict(dim=3, n=2, L=3, free=0),
    "3d-L3-freed": dict(dim=3, n=2, L=3, free=6),
    "3d-L50": dict(dim=3, n=2, L=50, free=0),
}


def library(work, dim, L):
    files = []
    for seed in range(1, L + 1):
        path = os.path.join(work, f"lib{dim}-{seed}.h5")
        if not os.path.exists(path):
            granvox.jam(dim=dim, n=12, pressure=1 / 144, protocol="fast", boundary="fix",
                        minimizer="newton", seed=seed, out=path)
        files.append(path)
    return files


def scores_of(design):
    """Every listed design's score (top_designs: 'score (surrogate s): a b ...')."""
    return [float(line.split(" ")[0]) for line in design["top_designs"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--goals", default="A_G,A_C")
    ap.add_argument("--json")
    ap.add_argument("--work", help="directory for the libraries (default: a temporary one)")
    args = ap.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="granvox-design-")
    os.makedirs(work, exist_ok=True)
    rows = []
    print("| case | goal | assignments | optimum | seeds finding it | median rank (worst) | "
          "median gap | median simulations | median s | exhaustive s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name in args.cases.split(","):
        c = CASES[name]
        files = library(work, c["dim"], c["L"])
        space = c["L"] ** (c["n"] ** c["dim"])
        for goal in args.goals.split(","):
            common = dict(n=c["n"], objective=goal, free_exterior=c["free"], free_seed=1)
            row = dict(case=name, goal=goal, space=space)
            everything = None
            if space <= 10 ** 5:
                t0 = time.time()
                everything = granvox.design(files, exhaustive=space, top=space, **common)
                row["exhaustive_seconds"] = time.time() - t0
                row["optimum"] = everything["best_score"]
                row["optimum_assignment"] = [int(a) for a in everything["best_assignment"]]
                all_scores = sorted(scores_of(everything), reverse=True)
            found, ranks, gaps, sims, secs, bests = 0, [], [], [], [], []
            for seed in range(args.seeds):
                t0 = time.time()
                d = granvox.design(files, exhaustive=0, seed=seed, **common)
                secs.append(time.time() - t0)
                sims.append(d["simulations"])
                bests.append(d["best_score"])
                if everything is not None:
                    tol = 1e-12 * max(1.0, abs(row["optimum"]))
                    ranks.append(1 + sum(1 for s in all_scores if s > d["best_score"] + tol))
                    gaps.append(row["optimum"] - d["best_score"])
                    found += ranks[-1] == 1
            row.update(seeds=args.seeds, found=found, ranks=ranks, gaps=gaps, simulations=sims,
                       seconds=secs, bests=bests)
            rows.append(row)
            if everything is not None:
                print(f"| {name} | {goal} | {space} | {row['optimum']:.6g} | {found} of "
                      f"{args.seeds} | {statistics.median(ranks):g} ({max(ranks)}) | "
                      f"{statistics.median(gaps):.3g} | {statistics.median(sims):g} | "
                      f"{statistics.median(secs):.2f} | {row['exhaustive_seconds']:.1f} |",
                      flush=True)
            else:
                top = max(bests)
                same = sum(1 for b in bests if b >= top - 1e-12 * max(1.0, abs(top)))
                print(f"| {name} | {goal} | {space:.3g} | (best of the seeds {top:.6g}) | "
                      f"{same} of {args.seeds} reach it | - | median "
                      f"{statistics.median(bests):.6g} | {statistics.median(sims):g} | "
                      f"{statistics.median(secs):.2f} | - |", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
