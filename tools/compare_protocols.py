#!/usr/bin/python3
"""Do two jamming protocols give the same ensemble?

usage: /usr/bin/python3 tools/compare_protocols.py GRANVOX_BIN [--dim D] [--n N] [--pressure P]
       [--seeds K] [--protocols A,B] [--json OUT.json]

A and B are protocol names of `granvox jam --protocol` (default paper,fast), each optionally with
a minimiser after a colon (enthalpy:lbfgs). Jams K packings with each (same seeds, so the same
random placements), computes the
modulus tensor of each by linear response (`granvox moduli`, stress definition), and compares the
distributions of the packing fraction phi, the excess contact number N_c - N_c^iso, the rattlers
and the moduli B_DC, G_DC, A_C with the two-sample Kolmogorov-Smirnov test
(scipy.stats.ks_2samp), and the means with their standard errors. Prints one line per quantity
and the total jamming time per protocol.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.stats import ks_2samp


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin")
    ap.add_argument("--dim", default="2")
    ap.add_argument("--n", default="32")
    ap.add_argument("--pressure", default="1e-4")
    ap.add_argument("--seeds", type=int, default=40)
    ap.add_argument("--protocols", default="paper,fast")
    ap.add_argument("--json")
    a = ap.parse_args()
    names = a.protocols.split(",")
    if len(names) != 2 or names[0] == names[1]:
        sys.exit("--protocols: two different protocols, e.g. fast,enthalpy")
    data = {name: [] for name in names}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, a.seeds + 1):
            for proto in data:
                cmd = [a.bin, "jam", "--dim", a.dim, "--n", a.n, "--pressure", a.pressure, "--seed",
                       str(seed), "--protocol", proto.split(":")[0], "--out",
                       os.path.join(tmp, "j.h5"), "--json"]
                if ":" in proto:
                    cmd += ["--minimizer", proto.split(":")[1]]
                rec = json.loads(subprocess.run(cmd, check=True, capture_output=True,
                                                text=True).stdout)
                mod = json.loads(subprocess.run(
                    [a.bin, "moduli", "--in", os.path.join(tmp, "j.h5"), "--json"], check=True,
                    capture_output=True, text=True).stdout)
                for key in ("B_DC", "G_DC", "A_C"):
                    rec[key] = mod[key]
                data[proto].append(rec)
                os.remove(os.path.join(tmp, "j.h5"))
    summary = {}
    print(f"D={a.dim} N={a.n} p_t={a.pressure}, {a.seeds} packings per protocol")
    A, B = names
    for key in ("phi", "excess_contacts", "rattlers", "B_DC", "G_DC", "A_C"):
        x = np.array([j[key] for j in data[A]], float)
        y = np.array([j[key] for j in data[B]], float)
        x, y = x[np.isfinite(x)], y[np.isfinite(y)]  # A_C is undefined where G_DC B_DC <= 0
        ks = ks_2samp(x, y)
        summary[key] = {A + "_mean": x.mean(), A + "_sem": x.std(ddof=1) / np.sqrt(len(x)),
                        B + "_mean": y.mean(), B + "_sem": y.std(ddof=1) / np.sqrt(len(y)),
                        "ks_statistic": ks.statistic, "ks_pvalue": ks.pvalue}
        s = summary[key]
        print(f"  {key:16s} {A} {s[A + '_mean']:.5f} +- {s[A + '_sem']:.5f}   {B} "
              f"{s[B + '_mean']:.5f} +- {s[B + '_sem']:.5f}   KS D = {ks.statistic:.3f}, "
              f"p = {ks.pvalue:.3f}")
    for proto, rows in data.items():
        t = sum(j["seconds"] for j in rows)
        summary[proto + "_seconds"] = t
        print(f"  {proto:5s}: {t:.2f} s in all, {t / len(rows):.3f} s per packing")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"summary": summary, "runs": data}, f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
