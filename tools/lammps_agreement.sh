#!/usr/bin/env bash
# LAMMPS against granvox on the same packing (docs/FORMAT.md, "LAMMPS input"): for 2D and 3D,
# pressures 1e-2, 1e-4, 1e-6 and both contact laws, jam N = 256 (seed 1, fast protocol), convert
# it to a LAMMPS data file with granvox's input and pair table, run `lmp -in` and print the
# relative differences of LAMMPS's energy and pressure from granvox's.
#   GRANVOX_BIN  the CLI (default build/cli/granvox);  POINTS  table rows (default 10000)
set -euo pipefail
bin=${GRANVOX_BIN:-build/cli/granvox}
points=${POINTS:-10000}
command -v lmp > /dev/null || { echo "lmp not found (Debian's lammps package)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# dim pressure potential rel_energy rel_pressure (table rows $points)"
for d in 2 3; do
    for p in 1e-2 1e-4 1e-6; do
        for pot in harmonic hertzian; do
            "$bin" jam --dim $d --n 256 --pressure $p --seed 1 --protocol fast --potential $pot \
                --out "$tmp/j.h5" --force --json > "$tmp/j.json"
            "$bin" convert --in "$tmp/j.h5" --out "$tmp/c.data" --table-points "$points" --force > /dev/null
            (cd "$tmp" && lmp -in c.in -log none -nocite > o.txt 2>&1)
            /usr/bin/python3 - "$tmp/j.json" "$tmp/o.txt" "$d $p $pot" <<'PY'
import json, re, sys
j = json.load(open(sys.argv[1]))
e, p = map(float, re.findall(r"granvox energy (\S+) pressure (\S+)", open(sys.argv[2]).read())[-1])
print(sys.argv[3], "%.1e %.1e" % (abs(e - j["energy"]) / j["energy"], abs(p - j["pressure"]) / j["pressure"]))
PY
        done
    done
done
