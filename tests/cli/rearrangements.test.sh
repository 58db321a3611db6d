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
# the shear with the pressure held instead of the volume: every state brought back to p
"$bin" rearrangements --in "$tmp/p2.h5" --test shear --hold pressure --json > "$tmp/p2-h.json" \
    && ok || bad "shear at fixed pressure"
json_check "$tmp/p2-h.json" "j['ok'] and j['changed'] and j['hold'] == 'pressure' and abs(j['pressure_at_dgamma_b'] / j['pressure'] - 1) <= 1e-3 and j['contacts_made'] + j['contacts_broken'] > 0"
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

# the Fig. 3a picture: a periodic packing and a 2 x 2 tessellation, their first shear change
# drawn; plot_contacts.py exits 1 if a broken contact of the JSON is not a contact of the file
bash "$src/tools/contact_picture.sh" "$(dirname "$bin")/.." "$tmp/pic" 2 32 shear 1 > "$tmp/pic.txt" \
    && ok || bad "contact_picture: $(cat "$tmp/pic.txt")"
grep -qE "pbc.h5:packing: [0-9]+ contacts drawn" "$tmp/pic.txt" && [ -s "$tmp/pic/contacts_2d_shear.png" ] \
    && ok || bad "contact picture output: $(cat "$tmp/pic.txt")"
expect 2 "N must be a multiple of 8" bash "$src/tools/contact_picture.sh" "$(dirname "$bin")/.." "$tmp/pic" 2 30

# bad input: exit 2, a message
expect 2 "--test must be" "$bin" rearrangements --in "$tmp/p2.h5" --test stretch
expect 2 "--shear must be xy in 2D" "$bin" rearrangements --in "$tmp/p2.h5" --test shear --shear yz
expect 2 "--hold must be" "$bin" rearrangements --in "$tmp/p2.h5" --test shear --hold area
expect 2 "--hold applies to --test shear only" "$bin" rearrangements --in "$tmp/p2.h5" --hold pressure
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
    "$ex" 2 tess 1e-4 1 6 > "$tmp/xt.csv" 2> "$tmp/xt.err" && ok || bad "example 2D tess"
    if $py - "$tmp/x2.csv" pbc 2 4 "$tmp/x3.csv" fix 3 4 "$tmp/xt.csv" tess 2 1 <<'PY'
import sys, csv, math
a = sys.argv[1:]
for path, boundary, dim, rows in zip(a[0::4], a[1::4], a[2::4], a[3::4]):
    r = list(csv.DictReader(open(path)))
    assert len(r) == int(rows), r
    for e in r:
        assert e['boundary'] == boundary and e['D'] == dim, e
        # a tessellation: 2 x 2 voxels of 6 grains each
        assert (e['voxels'], e['N']) == (('4', '24') if boundary == 'tess' else ('1', e['N'])), e
        dp, dg, dh = float(e['dp_b']), float(e['dgamma_b']), float(e['dgamma_b_held_p'])
        assert 1e-8 <= dp <= 0.1 and 0 < dg <= 1 and 0 < dh <= 1, e
        assert int(e['compress_broken']) + int(e['compress_made']) > 0, e
        assert int(e['shear_broken']) + int(e['shear_made']) > 0, e
        assert int(e['held_p_broken']) + int(e['held_p_made']) > 0, e
        # (a tessellation's voxels, jammed alone, share their walls once relaxed together)
        tolerance = 0.1 if boundary == 'tess' else 1e-2
        assert abs(float(e['pressure']) / (1e-7 if boundary == 'pbc' else 1e-4) - 1) < tolerance, e
PY
    then ok; else bad "example CSV"; fi
    grep -qE "dp_b ~ N\^\(-?[0-9.]+ \+- [0-9.]+\), dgamma_b ~ N\^\(-?[0-9.]+ \+- [0-9.]+\) at fixed volume, N\^" "$tmp/x2.err" && ok || bad "example fit: $(cat "$tmp/x2.err")"
    expect 2 "usage: rearrangements" "$ex" 4
    # the figure script reads what the example writes: the table has every boundary and test
    $py "$src/tools/plot_rearrangements.py" "$tmp/fig3.png" "$tmp/x2.csv" "$tmp/x3.csv" "$tmp/xt.csv" \
        > "$tmp/fig3.txt" && [ -s "$tmp/fig3.png" ] && ok || bad "plot_rearrangements"
    for want in "2 pbc dp_b fit" "3 fix dgamma_b_held_p fit" "2 tess dgamma_b 24 1 1"; do
        grep -q "^$want" "$tmp/fig3.txt" && ok || bad "plot_rearrangements table lacks '$want'"
    done
else
    bad "examples/rearrangements not built next to $bin"
fi

echo "rearrangements CLI: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
