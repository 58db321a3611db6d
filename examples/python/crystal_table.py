#!/usr/bin/env python3
"""The crystal table of the paper (Fig. 2a, the DFT crystals): counts per crystal system and the
mean and standard deviation of A_G, A_C and A^U over the 1181 elastic tensors of de Jong et al.
(2015), in the paper's convention, from Python.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/crystal_table.py \
        data/crystals_2015.json.gz [--convention paper|engineering] [--json]

It prints what `granvox crystals` prints, computed here with numpy from granvox.anisotropy (one
call for the whole stack of tensors); tests/python/test_examples.py checks that the two agree.
"""
import argparse
import json
import sys

import numpy as np

import granvox

# The paper's numbers (its Fig. 2a): mean +- standard deviation over the crystals.
PAPER = {"A_G": (0.15, 0.09), "A_C": (0.09, 0.08)}


def moments(x):
    """Mean and population standard deviation of the finite values (numpy's default)."""
    x = x[np.isfinite(x)]
    return float(np.mean(x)), float(np.std(x)), int(x.size)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("database", help="data/crystals_2015.json.gz of the repository")
    ap.add_argument("--convention", default="paper", choices=["paper", "engineering"])
    ap.add_argument("--json", action="store_true", help="machine-readable output")
    args = ap.parse_args()

    # 1. Read the database: a dict of arrays, elastic_tensor of shape (1181, 6, 6).
    db = granvox.read_crystals(args.database)
    C = db["elastic_tensor"]

    # 2. Every measure of every tensor in one call: arrays of shape (1181,).
    a = granvox.anisotropy(C, convention=args.convention)

    # 3. Counts per crystal system, and the statistics of the table.
    systems, counts = np.unique(db["crystal_system"], return_counts=True)
    table = {name: moments(a[name]) for name in ["A_G", "A_C", "A_U"]}
    if args.json:
        json.dump({"tensors": len(C), "counts": dict(zip(systems.tolist(), counts.tolist())),
                   **{k: {"mean": m, "std": s, "count": n} for k, (m, s, n) in table.items()}},
                  sys.stdout, indent=2)
        print()
        return
    print(f"{len(C)} tensors (convention {args.convention})")
    for s, n in sorted(zip(systems, counts), key=lambda e: -e[1]):
        print(f"  {s:<13} {n:5d}")
    for name, (m, s, _) in table.items():
        paper = PAPER.get(name)
        ref = f"   (paper {paper[0]:.2f} +- {paper[1]:.2f})" if paper else ""
        print(f"{name} = {m:.4f} +- {s:.4f}{ref}")


if __name__ == "__main__":
    main()
