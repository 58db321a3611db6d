#!/usr/bin/env bash
# CLI contract of `granvox elastic-analysis` (issue 34): closed forms of isotropic, cubic and
# square tensors through the JSON output, the text summary, stdin, and bad input (exit 2, the
# line or option named).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

expect 0 "usage: granvox elastic-analysis" "$bin" elastic-analysis --help
expect 0 "elastic-analysis +directional moduli" "$bin" --help

# --- isotropic 3D: lambda 1, mu 2 (E = mu (3 lambda + 2 mu)/(lambda + mu) = 14/3, nu = 1/6)
echo "5 1 1 0 0 0  1 5 1 0 0 0  1 1 5 0 0 0  0 0 0 2 0 0  0 0 0 0 2 0  0 0 0 0 0 2" > "$tmp/iso3.txt"
"$bin" elastic-analysis --density 2 --json "$tmp/iso3.txt" > "$tmp/iso3.json" && ok || bad "iso3"
json_check "$tmp/iso3.json" "j['dimension'] == 3 and j['density'] == 2 and len(j['tensors']) == 1"
json_check "$tmp/iso3.json" "(lambda t: abs(t['E_min'] - 14/3) < 1e-12 and abs(t['E_max'] - 14/3) < 1e-12 and abs(t['nu_min'] - 1/6) < 1e-12 and abs(t['G_max'] - 2) < 1e-12 and abs(t['beta_min'] - 1/(3*(1 + 4/3))) < 1e-12)(j['tensors'][0])"
# v_P = sqrt((lambda + 2 mu)/rho), v_S = sqrt(mu/rho) at rho = 2
json_check "$tmp/iso3.json" "(lambda t: abs(t['v_P_min'] - math.sqrt(2.5)) < 1e-12 and abs(t['v_S2_max'] - 1) < 1e-12 and t['waves_propagate'])(j['tensors'][0])"
json_check "$tmp/iso3.json" "(lambda t: t['symmetry_class'] == 'isotropic' and t['distance_isotropic'] < 1e-12 and t['positive_definite'] and t['line'] == 1)(j['tensors'][0])"
expect 0 "symmetry class isotropic" "$bin" elastic-analysis "$tmp/iso3.txt"

# --- cubic 3D (C11 3, C12 1.2, C44 0.7), rotated by 30 degrees about z: E extremes along <100>
# and <111> in closed form, the class cubic, and its axes turned by 30 degrees.
$py - "$tmp/cubic.txt" <<'PY'
import math, sys
import numpy as np
C = np.zeros((6, 6)); C[:3, :3] = 1.2; C[range(3), range(3)] = 3.0; C[range(3, 6), range(3, 6)] = 0.7
c, s = math.cos(math.pi / 6), math.sin(math.pi / 6)
Q = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
pairs = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
M = np.zeros((6, 6))
for a, (i, j) in enumerate(pairs):
    for b, (k, l) in enumerate(pairs):
        M[a, b] = Q[i, k] * Q[j, l] + (Q[i, l] * Q[j, k] if k != l else 0)
open(sys.argv[1], "w").write(" ".join(repr(v) for v in (M @ C @ M.T).ravel()) + "\n")
PY
"$bin" elastic-analysis --json "$tmp/cubic.txt" > "$tmp/cubic.json" && ok || bad "cubic"
# S11 = (C11 + C12)/((C11 - C12)(C11 + 2 C12)), S12 = -C12/(...), S44 = 1/C44
json_check "$tmp/cubic.json" "(lambda t, s11=(3+1.2)/((3-1.2)*(3+2.4)), s12=-1.2/((3-1.2)*(3+2.4)): abs(t['E_max'] - 1/s11) < 1e-11 and abs(t['E_min'] - 1/(s11 - 2*(s11 - s12 - 1/(2*0.7))/3)) < 1e-11)(j['tensors'][0])"
json_check "$tmp/cubic.json" "(lambda t: t['symmetry_class'] == 'cubic' and t['distance_cubic'] < 1e-12 and t['distance_isotropic'] > 0.01)(j['tensors'][0])"
# the cubic axes: each column along a rotated cube edge (up to sign and order)
json_check "$tmp/cubic.json" "(lambda A: all(min(abs(abs(A[0][k]*math.cos(math.pi/6) + A[1][k]*math.sin(math.pi/6)) - 1), abs(abs(-A[0][k]*math.sin(math.pi/6) + A[1][k]*math.cos(math.pi/6)) - 1), abs(abs(A[2][k]) - 1)) < 1e-7 for k in range(3)))(j['tensors'][0]['axes_cubic'])"

# --- 2D square, from stdin
echo "3 1 0  1 3 0  0 0 0.4" | "$bin" elastic-analysis --json - > "$tmp/sq.json" && ok || bad "stdin 2D"
json_check "$tmp/sq.json" "j['dimension'] == 2 and j['tensors'][0]['symmetry_class'] == 'square' and 'v_S_min' in j['tensors'][0]"

# --- the crystal summary on a 12-crystal subset of the database: counts as integers, one row per
# declared system, the counts summing to the tensors
$py - "$src/data/crystals_2015.json.gz" "$tmp/subset.json" <<'PY'
import gzip, json, sys
table = json.load(gzip.open(sys.argv[1], "rt"))
table["data"], table["index"] = table["data"][::100], table["index"][::100]
json.dump(table, open(sys.argv[2], "w"))
PY
"$bin" elastic-analysis --crystals "$tmp/subset.json" > "$tmp/subset.txt" && ok || bad "crystal summary"
grep -qE "^12 tensors at symmetry tolerance 0.01: [0-9]+ recovered" "$tmp/subset.txt" && ok || bad "summary line: $(head -1 "$tmp/subset.txt")"
grep -qE "^declared.found +isotropic +cubic" "$tmp/subset.txt" && ok || bad "table header"
! grep -q "e+0" "$tmp/subset.txt" && ok || bad "counts printed as floats"
$py - "$tmp/subset.txt" <<'PY' && ok || bad "confusion rows do not sum to 12"
import sys
rows = [l.split() for l in open(sys.argv[1])][2:9]
assert len(rows) == 7 and sum(int(x) for r in rows for x in r[1:]) == 12, rows
PY

# --- bad input: a singular tensor (its line named), bad options, missing files
{ cat "$tmp/iso3.txt"; echo "1 0 0 0 0 0  0 1 0 0 0 0  0 0 1 0 0 0  0 0 0 1 0 0  0 0 0 0 1 0  0 0 0 0 0 0"; } > "$tmp/singular.txt"
expect 2 "line 2: .*singular" "$bin" elastic-analysis "$tmp/singular.txt"
expect 2 "^granvox elastic-analysis: --density must be positive and finite, got 0" "$bin" elastic-analysis --density 0 "$tmp/iso3.txt"
expect 2 "--symmetry-tolerance must be positive and finite, got inf" "$bin" elastic-analysis --symmetry-tolerance inf "$tmp/iso3.txt"
expect 2 "cannot open" "$bin" elastic-analysis "$tmp/missing.txt"
expect 2 "iso3.txt" "$bin" elastic-analysis --crystals "$tmp/iso3.txt"
expect 2 "file.*required|required.*file" "$bin" elastic-analysis
# a bad line prints nothing, in text as in JSON
out=$("$bin" elastic-analysis "$tmp/singular.txt" 2>/dev/null); [ -z "$out" ] && ok || bad "text before the error: $out"

echo "elastic-analysis: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
