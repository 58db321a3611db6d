#!/usr/bin/python3
"""Do the paper and fast jamming protocols give the same ensemble?

usage: /usr/bin/python3 tools/compare_protocols.py GRANVOX_BIN [--dim D] [--n N] [--pressure P]
       [--seeds K] [--json OUT.json]

Jams K packings with each protocol (same seeds, so the same initial placements), computes the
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
    ap.add_argument("--json")
    a = ap.parse_args()
    data = {"paper": [], "fast": []}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, a.seeds + 1):
            for proto in data:
                cmd = [a.bin, "jam", "--dim", a.dim, "--n", a.n, "--pressure", a.pressure, "--seed",
                       str(seed), "--protocol", proto, "--out", os.path.join(tmp, "j.h5"), "--json"]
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
    for key in ("phi", "excess_contacts", "rattlers", "B_DC", "G_DC", "A_C"):
        x = np.array([j[key] for j in data["paper"]], float)
        y = np.array([j[key] for j in data["fast"]], float)
        x, y = x[np.isfinite(x)], y[np.isfinite(y)]  # A_C is undefined where G_DC B_DC <= 0
        ks = ks_2samp(x, y)
        summary[key] = {"paper_mean": x.mean(), "paper_sem": x.std(ddof=1) / np.sqrt(len(x)),
                        "fast_mean": y.mean(), "fast_sem": y.std(ddof=1) / np.sqrt(len(y)),
                        "ks_statistic": ks.statistic, "ks_pvalue": ks.pvalue}
        s = summary[key]
        print(f"  {key:16s} paper {s['paper_mean']:.5f} +- {s['paper_sem']:.5f}   fast {s['fast_mean']:.5f} "
              f"+- {s['fast_sem']:.5f}   KS D = {ks.statistic:.3f}, p = {ks.pvalue:.3f}")
    for proto, rows in data.items():
        t = sum(j["seconds"] for j in rows)
        summary[proto + "_seconds"] = t
        print(f"  {proto:5s}: {t:.2f} s in all, {t / len(rows):.3f} s per packing")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"summary": summary, "runs": data}, f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
