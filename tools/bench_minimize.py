#!/usr/bin/python3
"""Side-by-side minimisation benchmark: granvox FIRE 2.0 against LAMMPS min_style fire.

usage: /usr/bin/python3 tools/bench_minimize.py GRANVOX_BIN [--cases 3:256:0.655,...]
       [--seeds 1,2,3,4,5] [--tol 1e-14] [--dt 0.05] [--maxiter 1000000] [--corner]
       [--json OUT.json]

For every case D:N:phi and every seed, one random start (tools/bench_lammps/make_config.py
--seed S) is minimised first by LAMMPS (tools/bench_lammps/run_lammps.py: harmonic repulsion
tabulated with pair_style table linear 20001, min_modify norm max) and right after by
`granvox minimize` (exact harmonic forces, max force component), to the same tolerance, with the
same dt0 and iteration cap. Both get the cell centred on the origin, [-L/2, L/2)^D, and the
grains' images in it (`granvox minimize` always centres; --corner gives LAMMPS [0, L) instead).

Per run: iterations, minimisation time (LAMMPS: its loop time; granvox: its own timer), time per
iteration, the final max force (LAMMPS: its tabulated one and the exact one at its final state).
Per case: the medians over the seeds of both codes' times and times per iteration, and the ratio
of the median times (LAMMPS / granvox), with the range of the per-seed ratios.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CASES = "3:256:0.655,3:1024:0.655,3:1024:0.65,3:4096:0.655,2:256:0.86,2:1024:0.86,2:4096:0.86"


def run(cmd, check=True):
    p = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    if check and p.returncode not in (0, 1):   # granvox minimize exits 1 when not converged
        sys.exit("failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr[-2000:]))
    return p.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin")
    ap.add_argument("--cases", default=CASES)
    ap.add_argument("--seeds", default="1,2,3,4,5")
    ap.add_argument("--tol", default="1e-14")
    ap.add_argument("--dt", default="0.05")
    ap.add_argument("--maxiter", default="1000000", help="iteration cap of both codes")
    ap.add_argument("--corner", action="store_true", help="LAMMPS box [0, L) instead of [-L/2, L/2)")
    ap.add_argument("--json")
    a = ap.parse_args()
    rows, summary = [], []
    print(f"{'case':>18} {'seed':>4} | {'LAMMPS it':>9} {'s':>7} {'us/it':>6} {'fmax tab':>8} {'fmax exact':>10} "
          f"{'stop':>9} | {'granvox it':>10} {'s':>7} {'us/it':>6} {'fmax':>8} {'status':>9} | {'ratio':>5}")
    with tempfile.TemporaryDirectory() as tmp:
        for case in a.cases.split(","):
            d, n, phi = case.split(":")
            per = []
            for seed in a.seeds.split(","):
                conf = os.path.join(tmp, f"c_{d}_{n}_{seed}.txt")
                run(["/usr/bin/python3", os.path.join(HERE, "bench_lammps", "make_config.py"), "--dim", d, "--n", n,
                     "--phi", phi, "--seed", seed, "--out", conf])
                box = next(l.split()[2] for l in open(conf) if l.startswith("# box"))
                lcmd = ["/usr/bin/python3", os.path.join(HERE, "bench_lammps", "run_lammps.py"), conf, "--tol", a.tol,
                        "--dt", a.dt, "--maxiter", a.maxiter, "--json"] + ([] if a.corner else ["--centred"])
                lj = json.loads(run(lcmd, check=False).strip().splitlines()[-1])
                gj = json.loads(run([a.bin, "minimize", "--init", conf, "--box", box, "--tol", a.tol, "--dt", a.dt,
                                     "--max-iterations", a.maxiter, "--json"]))
                row = {"dim": int(d), "n": int(n), "phi": float(phi), "seed": int(seed), "tol": float(a.tol),
                       "lammps": lj, "granvox": gj, "ratio": lj["loop_time_s"] / gj["seconds"],
                       "lammps_us_per_it": 1e6 * lj["loop_time_s"] / max(1, lj["iterations"]),
                       "granvox_us_per_it": 1e6 * gj["seconds"] / max(1, gj["iterations"])}
                rows.append(row)
                per.append(row)
                stop = "tol" if lj.get("converged") else (lj.get("stop_reason") or "error")[:9]
                print(f"{'D=%s N=%s %s' % (d, n, phi):>18} {seed:>4} | {lj['iterations']:9d} {lj['loop_time_s']:7.3f} "
                      f"{row['lammps_us_per_it']:6.1f} {lj['fmax_lammps']:8.1e} "
                      f"{lj.get('fmax_component_exact', float('nan')):10.2e} {stop:>9} | "
                      f"{gj['iterations']:10d} {gj['seconds']:7.3f} {row['granvox_us_per_it']:6.1f} "
                      f"{gj['max_force']:8.1e} {gj['status'][:9]:>9} | {row['ratio']:5.2f}", flush=True)
            med = statistics.median
            s = {"case": case, "seeds": len(per),
                 "lammps_it": med(r["lammps"]["iterations"] for r in per),
                 "lammps_s": med(r["lammps"]["loop_time_s"] for r in per),
                 "lammps_us_per_it": med(r["lammps_us_per_it"] for r in per),
                 "lammps_converged": sum(bool(r["lammps"].get("converged")) for r in per),
                 "lammps_fmax_tab_max": max(r["lammps"]["fmax_lammps"] for r in per),
                 "lammps_fmax_exact_max": max(r["lammps"].get("fmax_component_exact", float("nan")) for r in per),
                 "granvox_it": med(r["granvox"]["iterations"] for r in per),
                 "granvox_s": med(r["granvox"]["seconds"] for r in per),
                 "granvox_us_per_it": med(r["granvox_us_per_it"] for r in per),
                 "granvox_converged": sum(r["granvox"]["status"] == "converged" for r in per),
                 "granvox_fmax_max": max(r["granvox"]["max_force"] for r in per),
                 "ratio_min": min(r["ratio"] for r in per), "ratio_max": max(r["ratio"] for r in per)}
            s["ratio_of_medians"] = s["lammps_s"] / s["granvox_s"]
            s["per_iteration_ratio"] = s["lammps_us_per_it"] / s["granvox_us_per_it"]
            summary.append(s)
            print(f"{'median D=%s N=%s %s' % (d, n, phi):>23} | {s['lammps_it']:9.0f} {s['lammps_s']:7.3f} "
                  f"{s['lammps_us_per_it']:6.1f} conv {s['lammps_converged']}/{s['seeds']} | {s['granvox_it']:10.0f} "
                  f"{s['granvox_s']:7.3f} {s['granvox_us_per_it']:6.1f} conv {s['granvox_converged']}/{s['seeds']} | "
                  f"ratio {s['ratio_of_medians']:.2f} (per seed {s['ratio_min']:.2f}-{s['ratio_max']:.2f}), "
                  f"per iteration {s['per_iteration_ratio']:.2f}", flush=True)
    print("\n| case | LAMMPS median it | LAMMPS median s | LAMMPS us/it | LAMMPS max fmax (tab / exact) | "
          "granvox median it | granvox median s | granvox us/it | granvox max fmax | ratio of medians | "
          "per-seed ratios | per-iteration ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for s in summary:
        d, n, phi = s["case"].split(":")
        print(f"| {d}D N={n} phi={phi} | {s['lammps_it']:.0f} | {s['lammps_s']:.3f} | {s['lammps_us_per_it']:.1f} | "
              f"{s['lammps_fmax_tab_max']:.1e} / {s['lammps_fmax_exact_max']:.1e}"
              f"{'' if s['lammps_converged'] == s['seeds'] else ' (%d/%d converged)' % (s['lammps_converged'], s['seeds'])} | "
              f"{s['granvox_it']:.0f} | {s['granvox_s']:.3f} | {s['granvox_us_per_it']:.1f} | "
              f"{s['granvox_fmax_max']:.1e}"
              f"{'' if s['granvox_converged'] == s['seeds'] else ' (%d/%d converged)' % (s['granvox_converged'], s['seeds'])} | "
              f"{s['ratio_of_medians']:.2f} | {s['ratio_min']:.2f}-{s['ratio_max']:.2f} | {s['per_iteration_ratio']:.2f} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"runs": rows, "summary": summary}, f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
