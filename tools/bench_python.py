#!/usr/bin/env python3
"""What a call through Python costs (docs/BENCHMARKS.md, "Python"):

1. one energy-and-gradient evaluation of a periodic packing, Packing.forces() called from a
   Python loop against the same evaluation in a C++ loop (Packing._time_gradient), at N = 64
   and N = 4096 in 2D and 3D (random grains at about the jamming density);
2. the anisotropy measures of 10^6 random tensors, granvox.anisotropy (a C++ loop over the
   stack) against numpy-vectorised closed forms of the same measures (tools/anisotropy_numpy.py).

    /usr/bin/python3 tools/bench_python.py BUILD [--tensors 1000000] [--json OUT.json]

BUILD is a build tree (its python/ holds the module). Medians of 5 repeats.
"""
import argparse
import json
import os
import platform
import statistics
import sys
import time

import numpy as np


def median_time(f, repeats=5):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def forces_overhead(gv, dim, n, calls):
    phi = 0.84 if dim == 2 else 0.64
    r = np.where(np.arange(n) < n // 2, 0.5, 0.7)
    vol = np.sum(np.pi * r**2) if dim == 2 else np.sum(4 / 3 * np.pi * r**3)
    L = (vol / phi) ** (1 / dim)
    x = np.random.default_rng(1).uniform(0, L, (n, dim))
    p = gv.periodic_packing(L * np.eye(dim), r, x)
    p.forces()

    def loop():
        for _ in range(calls):   # each result dropped before the next call, as in a minimiser
            p.forces()
    py = median_time(loop) / calls
    cpp = statistics.median(p._time_gradient(calls) for _ in range(5))
    return {"dim": dim, "N": n, "python_us": 1e6 * py, "cpp_us": 1e6 * cpp,
            "overhead_us": 1e6 * (py - cpp), "ratio": py / cpp}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("build")
    ap.add_argument("--tensors", type=int, default=1_000_000)
    ap.add_argument("--json")
    args = ap.parse_args()
    sys.path.insert(0, os.path.join(args.build, "python"))
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import granvox as gv
    import anisotropy_numpy

    out = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.processor()}",
           "granvox": gv.__version__, "numpy": np.__version__, "forces": [], "anisotropy": []}
    print("# one energy + gradient evaluation: Python call vs C++ loop (medians)")
    print(f"# {'D':>2} {'N':>6} {'python us':>10} {'C++ us':>10} {'overhead us':>12} {'ratio':>6}")
    for dim in (2, 3):
        for n in (64, 4096):
            r = forces_overhead(gv, dim, n, 20000 if n == 64 else 400)
            out["forces"].append(r)
            print(f"  {dim:2d} {n:6d} {r['python_us']:10.2f} {r['cpp_us']:10.2f} "
                  f"{r['overhead_us']:12.2f} {r['ratio']:6.2f}")

    print(f"# anisotropy of {args.tensors} tensors: granvox.anisotropy vs numpy closed forms")
    print("# granvox and numpy 'all': the 15 fields (measures, Voigt-Reuss with C^-1, smallest")
    print("# eigenvalue); numpy '7': G_DC ... A_C only")
    print(f"# {'D':>2} {'convention':>11} {'granvox s':>10} {'numpy s':>10} {'numpy/granvox':>14}"
          f" {'numpy 7 s':>10} {'max rel diff A_G, A_C':>22}")
    for dim in (2, 3):
        C, _, _ = gv.random_elastic_tensors(dim, 1.0, count=args.tensors, seed=1)
        for conv in ("paper", "engineering"):
            t_g = median_time(lambda: gv.anisotropy(C, convention=conv), 3)
            t_n = median_time(lambda: anisotropy_numpy.anisotropy(C, convention=conv), 3)
            t_7 = median_time(lambda: anisotropy_numpy.anisotropy(
                C, convention=conv, voigt_reuss=False, eigenvalues=False), 3)
            a = gv.anisotropy(C, convention=conv)
            b = anisotropy_numpy.anisotropy(C, convention=conv)
            diff = max(float(np.nanmax(np.abs(a[k] - b[k]) / np.abs(a[k]))) for k in ("A_G",
                                                                                    "A_C"))
            out["anisotropy"].append({"dim": dim, "convention": conv, "tensors": args.tensors,
                                      "granvox_s": t_g, "numpy_s": t_n, "ratio": t_n / t_g,
                                      "numpy_measures_only_s": t_7,
                                      "max_rel_diff": diff})
            print(f"  {dim:2d} {conv:>11} {t_g:10.3f} {t_n:10.3f} {t_n / t_g:14.2f} "
                  f"{t_7:10.3f} {diff:22.2e}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
