#!/usr/bin/python3
"""Do two jamming protocols give the same ensemble?

usage: /usr/bin/python3 tools/compare_protocols.py GRANVOX_BIN [--dim D] [--n N] [--pressure P]
       [--seeds K] [--protocols A,B] [--sweep K --pmax P --entries I,J,...] [--json OUT.json]

A and B are protocol names of `granvox jam --protocol` (default paper,fast), each optionally with
a minimiser after a colon (enthalpy:lbfgs). Jams K packings with each (same seeds, so the same
random placements), computes the
modulus tensor of each by linear response (`granvox moduli`, stress definition), and compares the
distributions of the packing fraction phi, the excess contact number N_c - N_c^iso, the rattlers
and the moduli B_DC, G_DC, A_C with the two-sample Kolmogorov-Smirnov test
(scipy.stats.ks_2samp), the means with their standard errors, and the per-seed differences
(the same placement for both) with the Wilcoxon signed-rank test (scipy.stats.wilcoxon). Prints
one line per quantity and the total jamming time per protocol.

With --sweep K each packing is jammed at --pressure and carried through K log-spaced pressures up
to --pmax (`granvox sweep`, the moduli at each), and the distributions are compared at the sweep
entries --entries (default: the first, the middle and the last): the packings at higher pressures
are the compressed jamming-onset packings (paper Sec. II B), so the protocol's steps between
pressures shape them too. B_DC is not in the sweep's report; G_DC, A_C and A_G are compared.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.stats import ks_2samp, wilcoxon


def compare(rows_a, rows_b, A, B, keys):
    """Means, standard errors, the two-sample KS test and the paired Wilcoxon test of each key
    between two lists of records, row k of each from seed k + 1; prints one line per key."""
    summary = {}
    for key in keys:
        xa = np.array([j[key] for j in rows_a], float)
        ya = np.array([j[key] for j in rows_b], float)
        # Row k of both lists is seed k + 1, the same random placement: the per-seed differences
        # are paired (Wilcoxon signed-rank), sharper than the two-sample KS test when the
        # placement explains much of the spread.
        both = np.isfinite(xa) & np.isfinite(ya)
        x, y = xa[np.isfinite(xa)], ya[np.isfinite(ya)]  # NaN where undefined (A_G_defined, A_C_defined)
        ks = ks_2samp(x, y)
        d = (ya - xa)[both]
        paired = wilcoxon(d).pvalue if np.count_nonzero(d) > 0 else 1.0
        summary[key] = {A + "_mean": x.mean(), A + "_sem": x.std(ddof=1) / np.sqrt(len(x)),
                        B + "_mean": y.mean(), B + "_sem": y.std(ddof=1) / np.sqrt(len(y)),
                        "ks_statistic": ks.statistic, "ks_pvalue": ks.pvalue,
                        "paired_mean_difference": d.mean(), "wilcoxon_pvalue": paired}
        s = summary[key]
        print(f"  {key:16s} {A} {s[A + '_mean']:.5f} +- {s[A + '_sem']:.5f}   {B} "
              f"{s[B + '_mean']:.5f} +- {s[B + '_sem']:.5f}   KS D = {ks.statistic:.3f}, "
              f"p = {ks.pvalue:.3f}; paired {B} - {A} {d.mean():+.5f}, Wilcoxon p = "
              f"{paired:.3f}")
    return summary


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin")
    ap.add_argument("--dim", default="2")
    ap.add_argument("--n", default="32")
    ap.add_argument("--pressure", default="1e-4")
    ap.add_argument("--seeds", type=int, default=40)
    ap.add_argument("--protocols", default="paper,fast")
    ap.add_argument("--sweep", type=int, default=0)
    ap.add_argument("--pmax", default="1e-2")
    ap.add_argument("--entries")
    ap.add_argument("--json")
    a = ap.parse_args()
    names = a.protocols.split(",")
    if len(names) != 2 or names[0] == names[1]:
        sys.exit("--protocols: two different protocols, e.g. fast,enthalpy")
    # Rows per (protocol, sweep entry); the entry is None for a plain jamming.
    entries = [None]
    if a.sweep:
        entries = ([int(k) for k in a.entries.split(",")] if a.entries else
                   sorted({0, (a.sweep - 1) // 2, a.sweep - 1}))
        if any(k < 0 or k >= a.sweep for k in entries):
            sys.exit(f"--entries: indices in 0 ... {a.sweep - 1}")
    data = {(name, k): [] for name in names for k in entries}
    seconds = {name: 0.0 for name in names}
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "j.h5")
        for seed in range(1, a.seeds + 1):
            for proto in names:
                common = ["--dim", a.dim, "--n", a.n, "--seed", str(seed), "--protocol",
                          proto.split(":")[0], "--out", out, "--force", "--json"]
                if ":" in proto:
                    common += ["--minimizer", proto.split(":")[1]]
                if a.sweep:
                    cmd = [a.bin, "sweep", "--pressures", str(a.sweep), "--pmin", a.pressure,
                           "--pmax", a.pmax] + common
                else:
                    cmd = [a.bin, "jam", "--pressure", a.pressure] + common
                rec = json.loads(subprocess.run(cmd, check=True, capture_output=True,
                                                text=True).stdout)
                seconds[proto] += rec["seconds"]
                if a.sweep:
                    for k in entries:
                        data[(proto, k)].append(rec["sweep"][k])
                else:
                    mod = json.loads(subprocess.run(
                        [a.bin, "moduli", "--in", out, "--json"], check=True,
                        capture_output=True, text=True).stdout)
                    for key in ("B_DC", "G_DC", "A_C"):
                        rec[key] = mod[key]
                    data[(proto, None)].append(rec)
                os.remove(out)
    A, B = names
    summary = {}
    if a.sweep:
        print(f"D={a.dim} N={a.n} sweeps of {a.sweep} pressures {a.pressure} ... {a.pmax}, "
              f"{a.seeds} packings per protocol")
        for k in entries:
            print(f"  entry {k}: p_t = {data[(A, k)][0]['target_pressure']:.3g}")
            summary[k] = compare(data[(A, k)], data[(B, k)], A, B,
                                 ("phi", "excess_contacts", "rattlers", "G_DC", "A_C", "A_G"))
    else:
        print(f"D={a.dim} N={a.n} p_t={a.pressure}, {a.seeds} packings per protocol")
        summary.update(compare(data[(A, None)], data[(B, None)], A, B,
                               ("phi", "excess_contacts", "rattlers", "B_DC", "G_DC", "A_C")))
    for proto in names:
        summary[proto + "_seconds"] = seconds[proto]
        print(f"  {proto:5s}: {seconds[proto]:.2f} s in all, {seconds[proto] / a.seeds:.3f} s "
              f"per {'sweep' if a.sweep else 'packing'}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"summary": summary,
                       "runs": {p if k is None else f"{p}/{k}": v for (p, k), v in data.items()}},
                      f, indent=1)
    return 0

if __name__ == "__main__":
    sys.exit(main())
