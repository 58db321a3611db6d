#!/usr/bin/env bash
# CLI contract of `granvox convert` (issue 33): a jammed packing to every format of other codes
# and back gives the same moduli bit for bit; LAMMPS itself reads the data file with granvox's
# input and pair table and prints granvox's energy and pressure, and its minimiser keeps the
# packing jammed; existing outputs, walls and bad options are refused before anything is written.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

expect 0 "usage: granvox convert --in FILE --out FILE" "$bin" convert --help

# --- every format and back: the same packing, the same C (2D and 3D)
for d in 2 3; do
    "$bin" jam --dim $d --n 32 --pressure 1e-3 --seed 4 --protocol fast --out "$tmp/j$d.h5" --json > "$tmp/j$d.json" && ok || bad "jam $d"
    "$bin" moduli --in "$tmp/j$d.h5" --json > "$tmp/m$d.json" && ok || bad "moduli $d"
    for ext in xyz data dump gsd; do
        "$bin" convert --in "$tmp/j$d.h5" --out "$tmp/c$d.$ext" --json > "$tmp/c$d.$ext.json" && ok || bad "convert $d to $ext"
        "$bin" convert --in "$tmp/c$d.$ext" --out "$tmp/b$d$ext.h5" > /dev/null && ok || bad "convert $d back from $ext"
        "$bin" moduli --in "$tmp/b$d$ext.h5" --json > "$tmp/mb$d$ext.json" && ok || bad "moduli $d $ext"
        $py - "$tmp/m$d.json" "$tmp/mb$d$ext.json" "$tmp/c$d.$ext.json" "$d" <<'PY' && ok || bad "round trip $d $ext"
import json, sys
a, b, r = (json.load(open(f)) for f in sys.argv[1:4])
d = int(sys.argv[4])
assert a["C_stress"] == b["C_stress"] and a["C_energy"] == b["C_energy"], "C differs"
assert r["dimension"] == d and r["n_grains"] == 32 and r["rotated"] is False and r["grain_sizes"] == 2
PY
    done
    [ -s "$tmp/c$d.in" ] && [ -s "$tmp/c$d.table" ] && ok || bad "no input script or table beside c$d.data"
done
$py - "$tmp/c3.data.json" <<'PY' && ok || bad "report of convert to lammps-data"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["in_format"] == "hdf5" and j["out_format"] == "lammps-data" and j["potential"] == "harmonic"
assert [w.rsplit("/", 1)[1] for w in j["written"]] == ["c3.data", "c3.in", "c3.table"], j["written"]
PY

# --- LAMMPS (Debian's lammps package) reads the data file through granvox's input: run 0 prints
# the energy and pressure granvox measured, to the table's precision, and its minimiser keeps
# the packing jammed (the pressure stays)
if command -v lmp > /dev/null; then
    for d in 2 3; do
        (cd "$tmp" && lmp -in "c$d.in" -log none -nocite > "lmp$d.out" 2>&1) && ok || bad "lmp run 0 $d: $(tail -5 "$tmp/lmp$d.out")"
        printf 'include c%s.in\nmin_style fire\nminimize 0 1e-13 20000 200000\nprint "after energy $(pe:%%.17g) pressure $(c_granvox_virial:%%.17g)"\n' $d > "$tmp/min$d.in"
        (cd "$tmp" && lmp -in "min$d.in" -log none -nocite > "lmpmin$d.out" 2>&1) && ok || bad "lmp minimize $d: $(tail -5 "$tmp/lmpmin$d.out")"
        $py - "$tmp/j$d.json" "$tmp/lmp$d.out" "$tmp/lmpmin$d.out" <<'PY' && ok || bad "LAMMPS energy and pressure $d"
import json, re, sys
j = json.load(open(sys.argv[1]))
def last(path, word):
    m = re.findall(word + r" energy (\S+) pressure (\S+)", open(path).read())
    assert m, "no '%s energy' line in %s" % (word, path)
    return [float(v) for v in m[-1]]
e, p = last(sys.argv[2], "granvox")
e2, p2 = last(sys.argv[3], "after")
assert abs(e - j["energy"]) <= 1e-9 * j["energy"], (e, j["energy"])
assert abs(p - j["pressure"]) <= 1e-9 * j["pressure"], (p, j["pressure"])
assert p2 > 0 and abs(p2 - p) <= 1e-6 * p and e2 <= e * (1 + 1e-12), (e, e2, p, p2)
PY
    done
else
    bad "lmp (Debian's lammps) is not installed: scripts/setup.sh installs it"
fi

# --- refusals: nothing written
expect 2 "c3.gsd: exists \(give --force to overwrite it\)" "$bin" convert --in "$tmp/j3.h5" --out "$tmp/c3.gsd"
expect 0 "" "$bin" convert --in "$tmp/j3.h5" --out "$tmp/c3.gsd" --force
expect 2 "cannot tell the format of '.*x.txt' from its extension .*give --out-format" "$bin" convert --in "$tmp/j3.h5" --out "$tmp/x.txt"
expect 2 "--out-format must be hdf5, extxyz, lammps-data, lammps-dump or gsd, got 'pdb'" "$bin" convert --in "$tmp/j3.h5" --out "$tmp/x.pdb" --out-format pdb
expect 2 "x.in: would be both the data file and its LAMMPS input" "$bin" convert --in "$tmp/j3.h5" --out "$tmp/x.in" --out-format lammps-data
expect 2 "names the potential 'harmonic', not --potential 'hertzian'" "$bin" convert --in "$tmp/j3.h5" --out "$tmp/x.xyz" --potential hertzian
expect 2 "--frame must be -1 \(the last\) or a frame number >= 0, got -2" "$bin" convert --in "$tmp/c3.dump" --out "$tmp/x.h5" --frame -2
expect 2 "has 1 frames, --frame 1 was asked for" "$bin" convert --in "$tmp/c3.gsd" --out "$tmp/x.h5" --frame 1
expect 2 "holds a 3D packing, but --dim 2 was asked for" "$bin" convert --in "$tmp/c3.data" --out "$tmp/x.h5" --dim 2
expect 2 "--dim 2 was asked for" "$bin" convert --in "$tmp/j3.h5" --out "$tmp/x.h5" --dim 2
expect 2 "is the file read" "$bin" convert --in "$tmp/c3.gsd" --out "$tmp/c3.gsd" --force
expect 2 "no.h5: cannot open" "$bin" convert --in "$tmp/no.h5" --out "$tmp/x.xyz"
expect 2 "--potential must be harmonic or hertzian, got 'lj'" "$bin" convert --in "$tmp/j3.h5" --out "$tmp/x.xyz" --potential lj
"$bin" jam --dim 3 --n 12 --boundary fix --pressure 1e-3 --seed 1 --protocol fast --out "$tmp/f.h5" > /dev/null && ok || bad "jam fix"
expect 2 "periodic packings only, and this one has 'fix' walls" "$bin" convert --in "$tmp/f.h5" --out "$tmp/f.data"
[ ! -e "$tmp/f.data" ] && [ ! -e "$tmp/f.in" ] && ok || bad "a refused conversion wrote files"
expect 0 "" "$bin" convert --in "$tmp/f.h5" --out "$tmp/f.xyz"
expect 2 "pbc=\"F F F\"" "$bin" convert --in "$tmp/f.xyz" --out "$tmp/f2.h5"
# --potential names the contact law of a file that has none (a dump), and goes into the record
"$bin" convert --in "$tmp/c2.dump" --out "$tmp/h.h5" --potential hertzian --json > "$tmp/h.json" && ok || bad "convert with --potential"
json_check "$tmp/h.json" "j['potential']=='hertzian' and j['in_format']=='lammps-dump'"
# LAMMPS runs the input from its own directory: the paths in it are relative to it
grep -qx "read_data c3.data" "$tmp/c3.in" && grep -q "^pair_coeff 1 1 c3.table GV_1_1$" "$tmp/c3.in" && ok || bad "paths in c3.in"

echo "convert: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
