#!/usr/bin/python3
"""Cost of one jammed packing: the jamming protocols against each other.

usage: /usr/bin/python3 tools/bench_jamming.py GRANVOX_BIN [--ns 64,128,256,512,1024]
       [--pressures 1e-7,1e-2] [--dims 2,3] [--seeds 1] [--protocols paper,fast] [--json OUT.json]

Runs `granvox jam --protocol NAME` for every (D, N, p_t, seed) and protocol (paper, fast,
enthalpy; NAME:MINIMISER picks the minimiser too, e.g. enthalpy:lbfgs) and prints a table of wall
time, minimisations and FIRE iterations, the packing fraction and excess contacts reached, the
final max force and the longest run of FIRE steps without progress in any minimisation (what
the stall test compares with its window, docs/BENCHMARKS.md "Stall test"). A jamming that
fails (a stalled minimisation included) is printed with its message and kept in the JSON. With
several seeds, the median time per (D, N, p_t, protocol) follows.
"""
import argparse
import json
import statistics
import os
import subprocess
import sys
import tempfile


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin")
    ap.add_argument("--ns", default="64,128,256,512,1024")
    ap.add_argument("--pressures", default="1e-7,1e-2")
    ap.add_argument("--dims", default="2,3")
    ap.add_argument("--seeds", default="1")
    ap.add_argument("--protocols", default="paper,fast")
    ap.add_argument("--json")
    a = ap.parse_args()
    rows = []
    groups = {}  # (D, N, p_t, protocol) -> seconds per seed (None: failed)
    with tempfile.TemporaryDirectory() as tmp:
        for d in a.dims.split(","):
            for p in a.pressures.split(","):
                for n in a.ns.split(","):
                    for seed in a.seeds.split(","):
                        for proto in a.protocols.split(","):
                            out = os.path.join(tmp, "j.h5")
                            cmd = [a.bin, "jam", "--dim", d, "--n", n, "--pressure", p, "--seed", seed,
                                   "--protocol", proto.split(":")[0], "--out", out, "--force", "--json"]
                            if ":" in proto:
                                cmd += ["--minimizer", proto.split(":")[1]]
                            r = subprocess.run(cmd, capture_output=True, text=True)
                            head = f"D={d} N={n:>5} p={p:>6} seed={seed} {proto:8s}:"
                            if r.returncode != 0:
                                rows.append({"dimension": int(d), "n": int(n), "pressure": float(p),
                                             "seed": int(seed), "protocol": proto, "failed": r.stderr.strip()})
                                print(f"{head} FAILED: {r.stderr.strip()[:300]}", flush=True)
                                groups.setdefault((d, n, p, proto), []).append(None)
                                continue
                            j = json.loads(r.stdout)
                            j["protocol"] = proto
                            rows.append(j)
                            groups.setdefault((d, n, p, proto), []).append(j["seconds"])
                            print(f"{head} {j['seconds']:8.2f} s "
                                  f"{j['minimisations']:6d} minimisations {j['iterations']:9d} iterations "
                                  f"phi={j['phi']:.6f} excess={j['excess_contacts']} "
                                  f"max_force={j['max_force']:.2e} "
                                  f"longest_stagnation={j['longest_stagnation']}", flush=True)
    if len(a.seeds.split(",")) > 1:
        for (d, n, p, proto), ts in groups.items():
            ok = [t for t in ts if t is not None]
            med = f"{statistics.median(ok):.2f} s" if len(ok) == len(ts) else "(some failed)"
            print(f"D={d} N={n:>5} p={p} {proto}: median {med} over {len(ts)} seeds")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
