#!/usr/bin/env python3
"""How the first contact change depends on the overlap threshold: an ensemble at p_t = 1e-7.

Jams SEEDS packings of N grains at p_t = 1e-7 (granvox jam, fast protocol, damped Newton) for each
of 2D and 3D, PBC and FIX cubic, and runs `granvox rearrangements` on each with the compression
test, the shear at fixed volume and the shear at fixed pressure, at the default threshold 1e-12
and at 1e-13, 1e-11 and 1e-10. Per test and threshold it counts the packings whose answer moved
from the default's: another increment (compression), a strain more than 2e-3 away (shear: twice
the bisection's precision), or other contacts made or broken (not compared when a fixed-volume shear
unjams the packing: every overlap then goes to zero together). A contact that breaks or forms
continuously crosses the threshold t at a strain shifted by t / (d delta / d gamma), ~ t / p_t of
the strain when its overlap changes by ~p_t over the strain: so at p_t = 1e-7 thresholds up to
~1e-12 should leave the answers where they are and 1e-10 should move some; below ~1e-13 a
rattler resting on a neighbour (overlap ~ the force tolerance, 1e-14) starts to count
(docs/PHYSICS.md 4.5).
Also prints the smallest overlap among each packing's grain-grain contacts above 1e-13.

usage: /usr/bin/python3 tools/threshold_check.py BUILD_DIR OUT_DIR [SEEDS=8] [N=64]
"""
import json
import os
import subprocess
import sys

import h5py
import numpy as np

REFERENCE = "1e-12"
OTHERS = ["1e-13", "1e-11", "1e-10"]
THRESHOLDS = [REFERENCE] + OTHERS
TESTS = [("compress", []), ("shear", ["--hold", "volume"]), ("shear", ["--hold", "pressure"])]


def smallest_overlap(path, periodic):
    with h5py.File(path, "r") as f:
        g = f["packing"]
        x, r, cell = g["positions"][...], g["radius"][...], g["cell"][...]
    d = x.shape[1]
    best = np.inf
    shifts = [np.array(s) for s in np.ndindex(*(3,) * d)] if periodic else [np.ones(d, int)]
    for s in shifts:
        delta = x[None, :, :] + (cell @ (s - 1))[None, None, :] - x[:, None, :]
        ov = 1 - np.linalg.norm(delta, axis=2) / (r[:, None] + r[None, :])
        ov = ov[(ov > 1e-13) & ~np.eye(len(r), dtype=bool)]
        if ov.size:
            best = min(best, ov.min())
    return best


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__.split("usage: ")[1])
    build, out = sys.argv[1], sys.argv[2]
    seeds = int(sys.argv[3]) if len(sys.argv) > 3 else 8
    n = int(sys.argv[4]) if len(sys.argv) > 4 else 64
    exe = os.path.join(build, "cli", "granvox")
    os.makedirs(out, exist_ok=True)
    for dim in (2, 3):
        for boundary in ("pbc", "fix"):
            moved = {(k, t): 0 for k in range(len(TESTS)) for t in OTHERS}
            done = {k: 0 for k in range(len(TESTS))}
            unjamming = {k: 0 for k in range(len(TESTS))}
            margins = []
            for seed in range(1, seeds + 1):
                h5 = os.path.join(out, "p_%dd_%s_%d.h5" % (dim, boundary, seed))
                jam = subprocess.run([exe, "jam", "--dim", str(dim), "--n", str(n), "--pressure",
                                      "1e-7", "--boundary", boundary, "--protocol", "fast",
                                      "--minimizer", "newton", "--seed", str(seed), "--out", h5, "--force"],
                                     capture_output=True, text=True)
                if jam.returncode != 0:
                    print("  %dD %s seed %d did not jam: %s" % (dim, boundary, seed,
                                                             jam.stderr.strip()[:200]))
                    continue
                margins.append(smallest_overlap(h5, boundary == "pbc"))
                for k, (test, extra) in enumerate(TESTS):
                    answers = []
                    for thr in THRESHOLDS:
                        run = subprocess.run([exe, "rearrangements", "--in", h5, "--test", test,
                                              "--threshold", thr, "--json"] + extra,
                                             capture_output=True, text=True)
                        if run.returncode != 0:
                            break
                        answers.append(json.loads(run.stdout))
                    if len(answers) < len(THRESHOLDS):
                        continue  # a relaxation failed: not a threshold question
                    if not all(ans["changed"] for ans in answers):
                        continue  # no change in range at some threshold: nothing to compare
                    done[k] += 1
                    a = answers[0]
                    # A fixed-volume shear that unjams the packing (p at dgamma_b below p_0 / 100)
                    # takes every overlap to zero together: which of them are below t at the
                    # bracket's end is not a property of the packing, so only its strain is
                    # compared.
                    unjams = test == "shear" and a["pressure_at_dgamma_b"] < a["pressure"] / 100
                    unjamming[k] += unjams
                    for t, b in zip(OTHERS, answers[1:]):
                        same = unjams or (a["made"] == b["made"] and a["broken"] == b["broken"])
                        if test == "compress":
                            same = same and a["increment"] == b["increment"]
                        else:
                            same = same and abs(a["dgamma_b"] - b["dgamma_b"]) <= 2e-3 * a[
                                "dgamma_b"]
                        if not same:
                            moved[(k, t)] += 1
                            print("  moved at %s: %dD %s seed %d %s %s: %s %s %s vs %s %s %s" % (
                                t, dim, boundary, seed, test, " ".join(extra),
                                a.get("dgamma_b", a.get("increment")), a["broken"], a["made"],
                                b.get("dgamma_b", b.get("increment")), b["broken"], b["made"]))
            for k, (test, extra) in enumerate(TESTS):
                print("%dD %s N = %d, %s %s, moved from threshold %s of %d packings (%d "
                      "unjamming): %s" % (dim, boundary, n, test, " ".join(extra), REFERENCE,
                                          done[k], unjamming[k], ", ".join(
                                              "%d at %s" % (moved[(k, t)], t) for t in OTHERS)))
            if margins:
                print("%dD %s: smallest grain-grain overlap above 1e-13, min %.2e median %.2e "
                      "over %d packings" % (
                    dim, boundary, min(margins), float(np.median(margins)), len(margins)))


if __name__ == "__main__":
    main()
