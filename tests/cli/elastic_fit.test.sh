#!/usr/bin/env bash
# CLI contract of `granvox elastic-fit` (issue 34): an isotropic 3D material measured by its wave
# speeds along seven directions (read from stdin) and a 2D cubic one by its Young's and shear
# moduli, each given back in closed form; the text output; bad input (exit 2, the entry named).
# tests/python/test_elastic_fit.py compares the JSON with Python field by field.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

expect 0 "usage: granvox elastic-fit" "$bin" elastic-fit --help
expect 0 "elastic-fit +the elastic tensor fitted" "$bin" --help

# --- isotropic 3D, lambda 1, mu 2, density 2: v_P = sqrt(5/2), v_S = 1 along any direction.
$py - > "$tmp/iso.json" <<'PY'
import json, math
dirs = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, 1], [1, 0, 1], [1, 1, 1]]
print(json.dumps({"density": 2, "waves": [{"n": n, "speeds": [math.sqrt(2.5), 1, 1]}
                                          for n in dirs]}))
PY
"$bin" elastic-fit --json - < "$tmp/iso.json" > "$tmp/iso_fit.json" && ok || bad "iso fit"
json_check "$tmp/iso_fit.json" "j['file'] == '<stdin>' and j['kind'] == 'waves' and j['measured'] == 21 and j['unknowns'] == 21"
json_check "$tmp/iso_fit.json" "max(abs(a - b) for r, s in zip(j['C'], [[5,1,1,0,0,0],[1,5,1,0,0,0],[1,1,5,0,0,0],[0,0,0,2,0,0],[0,0,0,0,2,0],[0,0,0,0,0,2]]) for a, b in zip(r, s)) < 1e-9"
json_check "$tmp/iso_fit.json" "j['rms_residual'] < 1e-12 and abs(j['G_V'] - 2) < 1e-9 and j['A_G'] < 1e-8"
expect 0 "kind: waves" "$bin" elastic-fit "$tmp/iso.json"

# --- 2D cubic (square) C11 3, C12 1, C66 0.5, measured by E at five angles (E(theta) holds the
# Fourier modes 0, 2, 4 of theta) and G at one: 1/E = a^T S a with a = (c^2, s^2, c s), 1/G =
# b^T S b with b = (-2 c s, 2 c s, c^2 - s^2), S = C^-1 (engineering shear).
$py - > "$tmp/sq.json" <<'PY'
import json, math
import numpy as np
S = np.linalg.inv(np.array([[3.0, 1, 0], [1, 3, 0], [0, 0, 0.5]]))
def young(t):
    c, s = math.cos(t), math.sin(t)
    a = np.array([c * c, s * s, c * s])
    return {"n": [c, s], "value": 1 / (a @ S @ a)}
def shear(t):
    c, s = math.cos(t), math.sin(t)
    b = np.array([-2 * c * s, 2 * c * s, c * c - s * s])
    return {"n": [c, s], "m": [-s, c], "value": 1 / (b @ S @ b)}
print(json.dumps({"young": [young(k * math.pi / 5) for k in range(5)], "shear": [shear(0.3)]}))
PY
"$bin" elastic-fit --json "$tmp/sq.json" > "$tmp/sq_fit.json" && ok || bad "square fit"
json_check "$tmp/sq_fit.json" "j['kind'] == 'moduli' and j['dimension'] == 2 and j['measured'] == 6 and j['unknowns'] == 6 and j['determined'] and j['invertible']"
json_check "$tmp/sq_fit.json" "max(abs(a - b) for r, s in zip(j['C'], [[3,1,0],[1,3,0],[0,0,0.5]]) for a, b in zip(r, s)) < 1e-12"

# --- too few data: said, not hidden
echo '{"young": [{"n": [1, 0], "value": 2}]}' > "$tmp/few.json"
"$bin" elastic-fit --json "$tmp/few.json" > "$tmp/few_fit.json" && ok || bad "few"
json_check "$tmp/few_fit.json" "not j['determined'] and j['rank'] == 1 and not j['invertible'] and all(v is None for r in j['C'] for v in r) and 'A_G' not in j"

# --- bad input
expect 2 "cannot open" "$bin" elastic-fit "$tmp/missing.json"
expect 2 "the argument \\('-1'\\) for option '--seed' is invalid" "$bin" elastic-fit "$tmp/missing.json" --seed -1
echo '{"waves": [{"n": [1, 0, 0], "moduli": [1, 1]}]}' > "$tmp/bad.json"
expect 2 "waves\[0\].moduli: must have 3 entries" "$bin" elastic-fit "$tmp/bad.json"
echo '{"waves": [{"n": [1, 0, 0], "moduli": [1, 1, 1]}' > "$tmp/bad.json"
expect 2 "invalid JSON" "$bin" elastic-fit "$tmp/bad.json"
echo '{"shear": [{"n": [1, 0], "m": [1, 0.5], "value": 1}]}' > "$tmp/bad.json"
expect 2 "shear plane 0: m is not perpendicular to n" "$bin" elastic-fit "$tmp/bad.json"
expect 2 "\-\-starts must be >= 1, got 0" "$bin" elastic-fit --starts 0 "$tmp/iso.json"
echo "elastic-fit: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
