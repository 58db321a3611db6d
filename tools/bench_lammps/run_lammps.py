#!/usr/bin/python3
"""Minimize one configuration with LAMMPS FIRE 2.0 and report what it did.

Reads a config written by make_config.py, writes a LAMMPS data file, one
table file (a section per atom-type pair) and an input deck into a temp
dir, runs `lmp` serially (OMP_NUM_THREADS=1, no accelerator suffix), parses
the log and checks the final state in numpy with the exact (untabulated)
model.  Prints one JSON object (--json) or one line of text.

Model: U = eps/2 (1 - r/s_ij)^2 for r < s_ij = r_i + r_j, eps = 1, unit
masses, periodic box.  LAMMPS side: pair_style table linear NTABLE, one
table per type pair with the exact energy and force (F = eps/s (1 - r/s))
on NTABLE points evenly spaced in r^2 from RMIN_FRAC*s_ij to just past s_ij
(see write_inputs), pair_modify shift no, neighbor SKIN bin, neigh_modify
every 1 delay 0 check yes, fix enforce2d in 2D, min_style fire with every
FIRE 2.0 parameter spelled out (LAMMPS defaults, tmax = --tmax), timestep
= --dt (FIRE's initial dt; dt_max = tmax*dt), `minimize 0.0 TOL MAXITER
MAXEVAL` (FIRE in this LAMMPS ignores MAXEVAL).

Timings: loop_time_s is LAMMPS's "Loop time" (the minimizer iterations
only); wall_time_s is the whole lmp process (MPI init, reading the tables,
setup, output).  loop_cpu_s = loop_time_s * LAMMPS's "% CPU use" (CPU
time of the loop) and process_cpu_s (user+sys of lmp) stay meaningful when
other jobs share the core.  With --repeat K the identical run is repeated K
times and the minima are reported (the machine's speed drifts by tens of %).

Usage: run_lammps.py CONFIG.txt [--tol 1e-14] [--dt 0.1] [--json]
"""
import argparse
import json
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

# FIRE 2.0 parameters (LAMMPS 29Sep2021/2022 defaults, written out explicitly)
FIRE = [("integrator", "eulerimplicit"), ("tmin", "0.02"),
        ("delaystep", "20"), ("dtgrow", "1.1"), ("dtshrink", "0.5"),
        ("alpha0", "0.25"), ("alphashrink", "0.99"), ("vdfmax", "2000"),
        ("halfstepback", "yes"), ("initialdelay", "yes")]


def read_config(path):
    """Return (dim, box, pos (n, dim), radii (n,), header dict)."""
    head, rows = {}, []
    with open(path) as fh:
        for line in fh:
            line = line.strip()
            if not line:
                continue
            if line.startswith("#"):
                parts = line[1:].split()
                if len(parts) == 2:
                    head[parts[0]] = parts[1]
                continue
            rows.append([float(v) for v in line.split()])
    dim, box = int(head["dim"]), float(head["box"])
    data = np.array(rows, dtype=float)
    if data.shape[1] != dim + 1:
        raise ValueError("%s: expected %d columns" % (path, dim + 1))
    return dim, box, data[:, :dim], data[:, dim], head


def exact_state(pos, radii, box, chunk=256):
    """Exact model at positions pos: per-grain forces, energy, virial sum
    sum_{i<j} r_ij . f_ij, contact count and min r_ij/s_ij (O(N^2) numpy)."""
    n, dim = pos.shape
    forces = np.zeros_like(pos)
    energy = virial = 0.0
    contacts, min_ratio = 0, np.inf
    for a in range(0, n, chunk):
        b = min(n, a + chunk)
        d = pos[a:b, None, :] - pos[None, :, :]          # r_i - r_j
        d -= box * np.round(d / box)                     # minimum image
        r = np.sqrt((d * d).sum(axis=2))
        s = radii[a:b, None] + radii[None, :]
        idx = np.arange(a, b)
        r[idx - a, idx] = np.inf                         # no self pair
        ratio = r / s
        min_ratio = min(min_ratio, ratio.min())
        touch = ratio < 1.0
        fmag = np.where(touch, (1.0 - ratio) / s, 0.0)   # eps = 1
        energy += 0.5 * np.where(touch, 0.5 * (1.0 - ratio) ** 2, 0.0).sum()
        virial += 0.5 * (fmag * np.where(touch, r, 0.0)).sum()
        contacts += int(touch.sum())
        with np.errstate(invalid="ignore"):
            unit = np.where(touch[..., None], d / r[..., None], 0.0)
        forces[a:b] = (fmag[..., None] * unit).sum(axis=1)
    return forces, energy, virial, contacts // 2, min_ratio


def write_inputs(work, dim, box, pos, radii, a):
    """Write data.lmp, pair.table and in.min into work (atom type k = k-th
    smallest radius; one table per type pair)."""
    kinds = sorted(set(radii.tolist()))
    types = np.array([kinds.index(r) + 1 for r in radii])
    lo, hi = (-0.5 * box, 0.5 * box) if a.centred else (0.0, box)
    if a.centred:   # the periodic images in [-L/2, L/2), as `granvox minimize` uses them
        pos = pos - box * np.floor(pos / box + 0.5)
    zlo, zhi = (-0.5, 0.5) if dim == 2 else (lo, hi)
    with open(os.path.join(work, "data.lmp"), "w") as fh:
        fh.write("granvox bench (tools/bench_lammps/run_lammps.py)\n\n")
        fh.write("%d atoms\n%d atom types\n\n" % (len(radii), len(kinds)))
        fh.write("%r %r xlo xhi\n%r %r ylo yhi\n%r %r zlo zhi\n\n"
                 % (lo, hi, lo, hi, zlo, zhi))
        fh.write("Masses\n\n")
        fh.writelines("%d 1.0\n" % (t + 1) for t in range(len(kinds)))
        fh.write("\nAtoms # atomic\n\n")
        for i, (p, t) in enumerate(zip(pos, types)):
            z = p[2] if dim == 3 else 0.0
            fh.write("%d %d %r %r %r\n" % (i + 1, t, p[0], p[1], z))
    # Tables are spaced in r^2 ("RSQ") with exactly --ntable points, the
    # grid LAMMPS uses internally for `linear`: it then takes the values as
    # they are (no spline re-interpolation).  The grid runs PAD bins past
    # s_ij so that r = s_ij is a grid point (the force kink falls on a knot)
    # and the "Pair distance > table outer cutoff" round-off abort, which
    # hits pairs relaxing to r -> s_ij from below, cannot happen.
    coeffs = []
    n, pad = a.ntable, 2
    with open(os.path.join(work, "pair.table"), "w") as fh:
        fh.write("# harmonic repulsion U = 1/2 (1 - r/s)^2, F = (1 - r/s)/s\n")
        for i in range(len(kinds)):
            for j in range(i, len(kinds)):
                s = kinds[i] + kinds[j]
                key = "T_%d_%d" % (i + 1, j + 1)
                lo = a.rmin_frac * s
                hi = math.sqrt(lo * lo + (s * s - lo * lo) * (n - 1) / (n - 1 - pad))
                k = np.arange(n)
                rr = np.sqrt(lo * lo + (hi * hi - lo * lo) * k / (n - 1))  # as LAMMPS
                x = np.maximum(1.0 - rr / s, 0.0)
                fh.write("\n%s\nN %d RSQ %r %r\n\n" % (key, n, lo, hi))
                fh.writelines("%d %.17g %.17g %.17g\n" % (q + 1, r, 0.5 * y * y, y / s)
                              for q, r, y in zip(k, rr, x))
                coeffs.append("pair_coeff %d %d pair.table %s" % (i + 1, j + 1, key))
    fire = " ".join("%s %s" % kv for kv in FIRE)
    deck = [
        "# generated by tools/bench_lammps/run_lammps.py",
        "units lj", "dimension %d" % dim, "boundary p p p",
        "atom_style atomic", "read_data data.lmp",
        "pair_style table linear %d" % a.ntable] + coeffs + [
        "pair_modify shift no",
        "neighbor %g bin" % a.skin, "neigh_modify every 1 delay 0 check yes"] + (
        ["fix twod all enforce2d"] if dim == 2 else []) + [
        "compute pvir all pressure NULL virial",
        "thermo_style custom step pe fmax fnorm c_pvir press",
        "thermo_modify norm no format float %.17g",
        "thermo 0",
        "timestep %r" % a.dt,
        "min_style fire",
        "min_modify norm %s dmax %r tmax %r %s" % (a.norm, a.dmax, a.tmax, fire),
        "minimize 0.0 %r %d %d" % (a.tol, a.maxiter, a.maxeval),
        "write_dump all custom final.dump id x y z "
        "modify sort id format float %.17g",
    ]
    with open(os.path.join(work, "in.min"), "w") as fh:
        fh.write("\n".join(deck) + "\n")


def parse_log(text):
    """Pull the minimization stats, the last thermo row and timings."""
    out = {}
    m = re.search(r"LAMMPS \((.*?)\)", text)
    out["lammps_version"] = m.group(1) if m else None
    m = re.search(r"Stopping criterion = (.*)", text)
    out["stop_reason"] = m.group(1).strip() if m else None
    m = re.search(r"Iterations, force evaluations = (\d+) (\d+)", text)
    if m:
        out["iterations"], out["force_evaluations"] = map(int, m.groups())
    m = re.search(r"Force max component initial, final = (\S+) (\S+)", text)
    # LAMMPS's own final "max component" (inf norm), 8 digits only
    out["stats_fmax_text"] = m.group(2) if m else None
    m = re.search(r"Loop time of (\S+) on (\d+) procs for (\d+) steps", text)
    if m:
        out["loop_time_s"] = float(m.group(1))
        out["procs"] = int(m.group(2))
    m = re.search(r"([\d.]+)% CPU use with", text)   # CPU / wall over the loop
    if m and "loop_time_s" in out:
        out["loop_cpu_s"] = out["loop_time_s"] * float(m.group(1)) / 100.0
    # thermo blocks: header "Step PotEng Fmax Fnorm c_pvir Press"
    lines = text.splitlines()
    rows = []
    for k, line in enumerate(lines):
        if line.split()[:1] == ["Step"] and "Fmax" in line:
            for row in lines[k + 1:]:
                f = row.split()
                if len(f) != 6 or not re.match(r"^\d+$", f[0]):
                    break
                rows.append([float(v) for v in f])
    if rows:
        last = rows[-1]
        out["energy_initial_lammps"] = rows[0][1]
        out["fmax_initial_lammps"] = rows[0][2]
        out["energy_lammps"], out["fmax_lammps"], out["fnorm_lammps"] = last[1:4]
        out["pressure_lammps"], out["press_thermo_lammps"] = last[4:6]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("config")
    ap.add_argument("--tol", type=float, default=1e-14,
                    help="LAMMPS ftol (force tolerance, see --norm)")
    ap.add_argument("--dt", type=float, default=0.1, help="initial FIRE dt")
    ap.add_argument("--tmax", type=float, default=10.0,
                    help="FIRE dt_max = tmax*dt (LAMMPS default 10)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run K times, report the minimum loop/wall time")
    ap.add_argument("--dmax", type=float, default=0.1,
                    help="max displacement per FIRE step (LAMMPS default)")
    ap.add_argument("--norm", default="max", choices=("max", "inf", "two"),
                    help="min_modify norm: max = largest per-grain |F_i| "
                         "(default), inf = largest component, two = |F|")
    ap.add_argument("--maxiter", type=int, default=10**6)
    ap.add_argument("--maxeval", type=int, default=10**8)
    ap.add_argument("--ntable", type=int, default=20001)
    ap.add_argument("--rmin-frac", type=float, default=1e-3,
                    help="tables start at rmin_frac*s_ij (must stay below "
                         "every pair's r/s_ij)")
    ap.add_argument("--skin", type=float, default=0.3)
    ap.add_argument("--centred", action="store_true",
                    help="box [-L/2, L/2) and the grains' images in it (default [0, L)): "
                         "halves the largest |x|, hence the spacing of doubles there")
    ap.add_argument("--lmp", default=shutil.which("lmp") or shutil.which("lmp_serial"))
    ap.add_argument("--keep", metavar="DIR", help="keep inputs/log in DIR")
    ap.add_argument("--no-check", action="store_true",
                    help="skip the O(N^2) numpy check of the final state")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    if not a.lmp:
        sys.exit("run_lammps.py: no lmp/lmp_serial on PATH (apt-get install lammps)")

    dim, box, pos, radii, head = read_config(a.config)
    n = len(radii)
    res = {"config": os.path.abspath(a.config), "dim": dim, "n": n,
           "box": box, "phi": float(head["phi"]) if "phi" in head else None,
           "seed": int(head["seed"]) if "seed" in head else None,
           "tol": a.tol, "norm": a.norm, "dt": a.dt, "tmax": a.tmax,
           "dmax": a.dmax,
           "ntable": a.ntable, "rmin_frac": a.rmin_frac, "centred": a.centred}
    if not a.no_check:
        res["min_r_over_sigma_initial"] = exact_state(pos, radii, box)[4]
        if res["min_r_over_sigma_initial"] <= a.rmin_frac:
            sys.exit("run_lammps.py: a pair starts at r/s = %g <= --rmin-frac;"
                     " pass a smaller --rmin-frac" % res["min_r_over_sigma_initial"])

    work = a.keep or tempfile.mkdtemp(prefix="bench_lammps_")
    os.makedirs(work, exist_ok=True)
    try:
        write_inputs(work, dim, box, pos, radii, a)
        cmd = [a.lmp, "-in", "in.min", "-log", "log.lammps", "-screen", "none",
               "-nocite"]
        env = dict(os.environ, OMP_NUM_THREADS="1")
        loops, cpus, walls, pcpus = [], [], [], []
        for _ in range(max(1, a.repeat)):   # serial LAMMPS is deterministic:
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)   # repeats only
            t0 = time.perf_counter()                            # re-time it
            proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True,
                                  text=True)
            walls.append(time.perf_counter() - t0)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            pcpus.append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
            with open(os.path.join(work, "log.lammps")) as fh:
                log = fh.read()
            parsed = parse_log(log)
            if proc.returncode != 0 or "loop_time_s" not in parsed:
                break
            loops.append(parsed["loop_time_s"])
            cpus.append(parsed.get("loop_cpu_s", float("nan")))
        res["lammps_cmd"] = " ".join(cmd)
        res["lammps_rc"] = proc.returncode
        res.update(parsed)
        res["wall_time_s"] = min(walls)
        res["process_cpu_s"] = min(pcpus)
        if loops:
            res["loop_time_s"] = min(loops)
            res["loop_times_s"] = loops
            res["loop_cpu_s"] = min(cpus)
        if proc.returncode != 0 or res.get("stop_reason") is None:
            err = [l for l in log.splitlines() if l.startswith("ERROR")]
            res["error"] = (err or [proc.stderr.strip()[-500:]])[-1]
        elif not a.no_check:
            fin = np.loadtxt(os.path.join(work, "final.dump"), skiprows=9)
            fpos = fin[:, 1:1 + dim]
            if dim == 2:   # fix enforce2d must have kept every grain at z = 0
                res["max_abs_z_final"] = float(np.abs(fin[:, 3]).max())
            f, e, vir, nc, mr = exact_state(fpos, radii, box)
            res["fmax_component_exact"] = float(np.abs(f).max())
            res["fmax_grain_norm_exact"] = float(np.sqrt((f * f).sum(1)).max())
            res["fnorm_exact"] = float(np.sqrt((f * f).sum()))
            res["energy_exact"] = e
            res["pressure_exact"] = vir / (dim * box ** dim)
            res["contacts"] = nc
            res["min_r_over_sigma_final"] = mr
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    res["converged"] = res.get("stop_reason") in ("force tolerance", "forces are zero")
    if res.get("iterations"):
        res["us_per_iteration"] = 1e6 * res["loop_time_s"] / res["iterations"]
        res["us_per_iteration_cpu"] = 1e6 * res["loop_cpu_s"] / res["iterations"]
    if a.json:
        print(json.dumps(res))
    else:
        keys = ["dim", "n", "phi", "stop_reason", "iterations", "force_evaluations",
                "fmax_lammps", "fmax_component_exact", "energy_lammps",
                "pressure_lammps", "loop_time_s", "loop_cpu_s", "wall_time_s",
                "us_per_iteration", "us_per_iteration_cpu"]
        print(" ".join("%s=%s" % (k, res.get(k)) for k in keys))
    return 0 if "error" not in res else 1


if __name__ == "__main__":
    sys.exit(main())
