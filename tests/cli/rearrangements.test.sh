#!/usr/bin/env bash
# CLI contract of issue 12 (contact changes): granvox rearrangements finds the smallest pressure
# increment and simple shear that change a stored packing's contacts, in a periodic cell, in
# fixed walls and in a tessellation, in 2D and 3D; the answer does not move with the overlap
# threshold; bad input (options, a packing off force balance) exits 2 with a message.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

expect 0 "usage: granvox rearrangements" "$bin" rearrangements --help

"$bin" jam --dim 2 --n 16 --pressure 1e-4 --protocol fast --minimizer newton --seed 2 \
    --out "$tmp/p2.h5" > /dev/null && ok || bad "jam 2D pbc"
"$bin" jam --dim 3 --n 8 --pressure 1e-3 --boundary fix --protocol fast --minimizer newton \
    --seed 1 --out "$tmp/f3.h5" > /dev/null && ok || bad "jam 3D fix"
for f in p2 f3; do
    "$bin" rearrangements --in "$tmp/$f.h5" --test compress --increments 30 --dp-min 1e-7 \
        --json > "$tmp/$f-c.json" && ok || bad "compress $f"
    json_check "$tmp/$f-c.json" "j['ok'] and j['changed'] and 0 < j['dp_b'] <= 0.1 and j['dp_last_unchanged'] < j['dp_b'] and j['contacts_made'] + j['contacts_broken'] > 0 and j['pressure_reached'] > j['pressure']"
    "$bin" rearrangements --in "$tmp/$f.h5" --test shear --precision 1e-3 --json \
        > "$tmp/$f-s.json" && ok || bad "shear $f"
    json_check "$tmp/$f-s.json" "j['ok'] and j['changed'] and 0 < j['dgamma_lower'] < j['dgamma_b'] <= j['dgamma_b'] * (1 + 1e-3) and j['contacts_made'] + j['contacts_broken'] > 0"
    # another threshold, three decades up: the same increment and the same contacts
    "$bin" rearrangements --in "$tmp/$f.h5" --test compress --increments 30 --dp-min 1e-7 \
        --threshold 1e-9 --json > "$tmp/$f-c9.json" && ok || bad "compress $f threshold"
    $py - "$tmp/$f-c.json" "$tmp/$f-c9.json" <<'PY' && ok || bad "threshold moved the answer ($f)"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert a['increment'] == b['increment'] and a['made'] == b['made'] and a['broken'] == b['broken'], (a, b)
PY
done
# the 3D voxel sheared in xz, and its wall contacts named
"$bin" rearrangements --in "$tmp/f3.h5" --test shear --shear xz > "$tmp/f3-xz.txt" && ok || bad "shear xz"
grep -qE "^dgamma_b: [0-9.e-]+" "$tmp/f3-xz.txt" && ok || bad "text output: $(cat "$tmp/f3-xz.txt")"

# a tessellation (flexible walls, its interior vertex free)
"$bin" jam --dim 2 --n 6 --pressure 1e-2 --boundary fix --protocol fast --minimizer newton \
    --seed 1 --out "$tmp/v2.h5" > /dev/null && ok || bad "jam voxel"
"$bin" tessellate --library "$tmp/v2.h5" --n 2 --out "$tmp/t2.h5" > /dev/null && ok || bad "tessellate"
"$bin" rearrangements --in "$tmp/t2.h5" --path tessellation --test shear --json > "$tmp/t2-s.json" \
    && ok || bad "shear a tessellation"
json_check "$tmp/t2-s.json" "j['ok'] and j['boundary'] == 'flex' and j['grains'] == 24"

# bad input: exit 2, a message
expect 2 "--test must be" "$bin" rearrangements --in "$tmp/p2.h5" --test stretch
expect 2 "--shear must be xy in 2D" "$bin" rearrangements --in "$tmp/p2.h5" --test shear --shear yz
expect 2 "--precision" "$bin" rearrangements --in "$tmp/p2.h5" --test shear --precision 2
expect 2 "--increments" "$bin" rearrangements --in "$tmp/p2.h5" --increments 0
expect 2 "--dp-max must be >= --dp-min" "$bin" rearrangements --in "$tmp/p2.h5" --dp-min 1 --dp-max 0.1
expect 2 "--threshold" "$bin" rearrangements --in "$tmp/p2.h5" --threshold -1
expect 2 "cannot open|No such file|does not exist" "$bin" rearrangements --in "$tmp/missing.h5"
expect 2 "dimension 2, but --dim 3" "$bin" rearrangements --in "$tmp/p2.h5" --dim 3
$py - "$tmp/p2.h5" "$tmp/moved.h5" <<'PY' && ok || bad "perturb a packing"
import shutil, sys, h5py
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], 'r+') as f:
    x = f['packing/positions']
    a = x[...]
    a.flat[0] += 1e-3
    x[...] = a
PY
expect 2 "not at force balance" "$bin" rearrangements --in "$tmp/moved.h5"

# --- examples/rearrangements (built next to the CLI): the tests over N and seeds, and the fits
ex="$(dirname "$bin")/../examples/rearrangements"
if [ -x "$ex" ]; then
    "$ex" 2 pbc 1e-7 2 8 16 > "$tmp/x2.csv" 2> "$tmp/x2.err" && ok || bad "example 2D pbc"
    "$ex" 3 fix 1e-4 2 6 8 > "$tmp/x3.csv" 2> "$tmp/x3.err" && ok || bad "example 3D fix"
    if $py - "$tmp/x2.csv" pbc 2 "$tmp/x3.csv" fix 3 <<'PY'
import sys, csv, math
for path, boundary, dim in ((sys.argv[1], sys.argv[2], sys.argv[3]), (sys.argv[4], sys.argv[5], sys.argv[6])):
    r = list(csv.DictReader(open(path)))
    assert len(r) == 4, r
    for e in r:
        assert e['boundary'] == boundary and e['D'] == dim, e
        dp, dg = float(e['dp_b']), float(e['dgamma_b'])
        assert 1e-8 <= dp <= 0.1 and 0 < dg <= 1, e
        assert int(e['compress_broken']) + int(e['compress_made']) > 0, e
        assert int(e['shear_broken']) + int(e['shear_made']) > 0, e
        assert abs(float(e['pressure']) / (1e-7 if boundary == 'pbc' else 1e-4) - 1) < 1e-2, e
PY
    then ok; else bad "example CSV"; fi
    grep -qE "dp_b ~ N\^\(-?[0-9.]+ \+- [0-9.]+\), dgamma_b ~ N\^" "$tmp/x2.err" && ok || bad "example fit: $(cat "$tmp/x2.err")"
    expect 2 "usage: rearrangements" "$ex" 4
else
    bad "examples/rearrangements not built next to $bin"
fi

echo "rearrangements CLI: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
