#!/usr/bin/env bash
# CLI contract of issue 2: anisotropy, crystals, random-tensors; --help, --json, and exit code 2
# with a message naming the line or field for every kind of bad input.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# --- help for every subcommand
expect 0 "usage: granvox <command>" "$bin" --help
for c in anisotropy crystals random-tensors; do expect 0 "usage: granvox $c" "$bin" "$c" --help; done
expect 2 "unknown command" "$bin" frobnicate
expect 2 "" "$bin"

# --- anisotropy: an isotropic 3D tensor (lambda 1, mu 2) and a 2D cubic one, via a file and stdin
iso3="5 1 1 0 0 0  1 5 1 0 0 0  1 1 5 0 0 0  0 0 0 2 0 0  0 0 0 0 2 0  0 0 0 0 0 2"
printf '# comment\n%s\n\n' "$iso3" > "$tmp/iso3.txt"
"$bin" anisotropy --convention engineering --json "$tmp/iso3.txt" > "$tmp/a.json" && ok || bad "anisotropy iso3"
json_check "$tmp/a.json" "j['dimension']==3 and j['tensors'][0]['A_G']==0 and j['tensors'][0]['A_C']==0 and abs(j['tensors'][0]['G_DC']-2)<1e-14 and j['tensors'][0]['line']==2 and abs(j['tensors'][0]['A_U'])<1e-12 and abs(j['tensors'][0]['min_eigenvalue']-2)<1e-12"
"$bin" anisotropy --json "$tmp/iso3.txt" > "$tmp/b.json" && ok || bad "paper (the default)"
json_check "$tmp/b.json" "abs(j['tensors'][0]['G_DC']-8)<1e-13 and j['convention']=='paper'"
# 2D square tensor C11=3, C12=1, C33=2: Delta=-2, G_DC = C33 + Delta/4 = 1.5, G_AC = 2/sqrt(32)
echo "3 1 0 1 3 0 0 0 2" | "$bin" anisotropy --convention engineering --json - > "$tmp/c.json" && ok || bad "stdin 2D"
json_check "$tmp/c.json" "j['dimension']==2 and abs(j['tensors'][0]['G_DC']-1.5)<1e-14 and abs(j['tensors'][0]['G_AC']-2/math.sqrt(32))<1e-14"
"$bin" anisotropy "$tmp/iso3.txt" | grep -q "min_eig" && ok || bad "text output"
# a tensor with a negative eigenvalue is reported, not rejected
echo "1 0 0 0 1 0 0 0 -0.5" | "$bin" anisotropy --json - > "$tmp/d.json" && ok || bad "negative eig"
json_check "$tmp/d.json" "j['tensors'][0]['min_eigenvalue']==-0.5 and j['tensors'][0]['A_C_defined']==False and j['tensors'][0]['A_C'] is None"

# --- anisotropy: bad input, exit 2, message names the line
printf '1 2 3\n' > "$tmp/count.txt"
expect 2 ":1:.*3" "$bin" anisotropy "$tmp/count.txt"
printf '# x\n3 1 0 1 3 0 0 0 2\n%s\n' "$iso3" > "$tmp/mixed.txt"
expect 2 ":3:" "$bin" anisotropy "$tmp/mixed.txt"
printf '3 1 0 1 3 0 0 0 abc\n' > "$tmp/nan1.txt"
expect 2 ":1:.*field 9" "$bin" anisotropy "$tmp/nan1.txt"
printf '3 1 0 1 3 0 0 0 nan\n' > "$tmp/nan2.txt"
expect 2 ":1:.*field 9" "$bin" anisotropy "$tmp/nan2.txt"
printf '3 1 0 1.5 3 0 0 0 2\n' > "$tmp/asym.txt"
expect 2 ":1:.*(symmetric|asymmetr)" "$bin" anisotropy "$tmp/asym.txt"
expect 2 "cannot open" "$bin" anisotropy "$tmp/missing.txt"
expect 2 "convention" "$bin" anisotropy --convention voigt "$tmp/iso3.txt"
expect 2 "" "$bin" anisotropy
expect 2 "" "$bin" anisotropy --no-such-option "$tmp/iso3.txt"

# --- crystals: the database in data/ (its checksum, then the paper's numbers)
db="$src/data/crystals_2015.json.gz"
(cd "$src/data" && sha256sum --quiet -c SHA256SUMS) && ok || bad "data/SHA256SUMS"
"$bin" crystals --convention paper --json "$db" > "$tmp/f.json" && ok || bad "crystals"
json_check "$tmp/f.json" "j['tensors']==1181 and j['counts']=={'cubic':452,'hexagonal':239,'trigonal':59,'tetragonal':193,'orthorhombic':193,'monoclinic':45,'triclinic':0} and round(j['A_G']['mean'],2)==0.15 and round(j['A_G']['std'],2)==0.09 and round(j['A_C']['mean'],2)==0.09 and round(j['A_C']['std'],2)==0.08 and j['max_abs_diff_A_U_vs_database']<0.01"
"$bin" crystals --convention engineering --json "$db" > "$tmp/g.json" && ok || bad "engineering"
json_check "$tmp/g.json" "round(j['A_G']['mean'],2)==0.15 and round(j['A_C']['mean'],2)==0.18"
head -c 1000 "$db" > "$tmp/trunc.json.gz"
expect 2 "gzip" "$bin" crystals "$tmp/trunc.json.gz"
printf '{"columns": ["material_id"], "data": [[' > "$tmp/broken.json"
expect 2 "JSON" "$bin" crystals "$tmp/broken.json"
printf '{"columns": ["material_id"], "index": [0], "data": [["mp-1"]]}' > "$tmp/nocol.json"
expect 2 "missing column" "$bin" crystals "$tmp/nocol.json"
expect 2 "cannot open" "$bin" crystals "$tmp/none.json.gz"

# --- random-tensors: HDF5 output with the documented schema, deterministic per seed
"$bin" random-tensors --dim 3 --per-delta 200 --deltas 5 --seed 4 --out "$tmp/r.h5" --json > "$tmp/r.json" && ok || bad "random-tensors"
json_check "$tmp/r.json" "j['tensors']==1000 and len(j['deltas'])==5 and abs(j['deltas'][0]['delta']-1e-5)<1e-18 and abs(j['deltas'][-1]['delta']-1e5)<1e-8"
"$bin" random-tensors --dim 2 --per-delta 100 --deltas 3 --seed 4 --out "$tmp/r2.h5" > /dev/null && ok || bad "random 2D"
"$bin" random-tensors --dim 3 --per-delta 200 --deltas 5 --seed 4 --out "$tmp/r_again.h5" > /dev/null && ok || bad "random again"
if $py - "$tmp/r.h5" "$tmp/r_again.h5" "$tmp/r2.h5" <<'PY'
import sys, h5py, numpy as np
a, b, c = (h5py.File(p, 'r') for p in sys.argv[1:4])
assert a['A_G'].shape == (5, 200) and a['A_C'].shape == (5, 200) and a['stable'].shape == (5, 200)
assert a['stable'].dtype == np.uint8 and a['delta'].shape == (5,)
assert a.attrs['dimension'] == 3 and c.attrs['dimension'] == 2 and c['A_G'].shape == (3, 100)
for k in ('A_G', 'A_C', 'min_eigenvalue', 'stable'):
    assert np.array_equal(a[k][()], b[k][()], equal_nan=(k != 'stable')), k
st = a['stable'][()].astype(bool)
assert np.array_equal(st, a['min_eigenvalue'][()] > 0)
assert 0 < st.mean() < 1            # some stable, some not
assert np.all(a['A_G'][()][st] > 0)
PY
then ok; else bad "HDF5 content"; fi
expect 2 "dim" "$bin" random-tensors --dim 4 --out "$tmp/x.h5"
expect 2 "per-delta" "$bin" random-tensors --per-delta 0 --out "$tmp/x.h5"
expect 2 "the argument \\('-4'\\) for option '--seed' is invalid" "$bin" random-tensors --seed -4 --out "$tmp/x.h5"
expect 2 "" "$bin" random-tensors --per-delta 10
echo keep > "$tmp/keep.h5"
expect 2 "" "$bin" random-tensors --per-delta 10 --deltas 0 --out "$tmp/keep.h5"
grep -q keep "$tmp/keep.h5" && ok || bad "existing output was clobbered by a failed run"
expect 2 "" "$bin" random-tensors --per-delta 10 --deltas 2 --out "$tmp/no/such/dir/x.h5"

# --- one policy for every command (docs/CLI.md)
# Every command's usage line lists every option its --help lists, and shows defaults as typed.
for c in $("$bin" --help | sed -n 's/^  \([a-z][a-z-]*\)  .*/\1/p'); do
    "$bin" "$c" --help > "$tmp/help_$c.txt" 2>&1 && ok || bad "$c --help"
    $py - "$tmp/help_$c.txt" "$c" <<'PY' && ok || bad "usage line of $c"
import re, sys
text = open(sys.argv[1]).read()
usage = text.splitlines()[0]
assert usage.startswith("usage: granvox " + sys.argv[2]), usage
options = re.findall(r"^  (?:-\w \[ )?--([a-z][a-z0-9-]*)", text, re.M)
assert options, text
positional = {"file", "config"}
missing = [o for o in options if o != "help" and o not in positional and "--" + o not in usage.split()
           and "[--" + o not in usage and "[--" + o + "]" not in usage]
assert not missing, (usage, missing)
long_defaults = re.findall(r"\(=(-?[0-9.]+e?-?[0-9]*)\)", text)
assert all(len(d.replace("-", "").replace(".", "")) < 15 for d in long_defaults), long_defaults
PY
done
# Existing outputs are refused unless --force, before any work; missing directories are refused.
"$bin" random-tensors --per-delta 10 --deltas 2 --out "$tmp/once.h5" > /dev/null && ok || bad "random once"
expect 2 "once.h5: exists \(give --force to overwrite it\)" "$bin" random-tensors --per-delta 10 --deltas 2 --out "$tmp/once.h5"
expect 0 "" "$bin" random-tensors --per-delta 10 --deltas 2 --out "$tmp/once.h5" --force
"$bin" jam --dim 2 --n 8 --pressure 1e-2 --out "$tmp/j.h5" --json > "$tmp/j.json" && ok || bad "jam"
json_check "$tmp/j.json" "j['protocol']=='fast'"  # the one default protocol
expect 2 "j.h5: exists \(give --force to overwrite it\)" "$bin" jam --dim 2 --n 8 --pressure 1e-2 --out "$tmp/j.h5"
echo x > "$tmp/j.xyz"
expect 2 "j.xyz: exists \(give --force" "$bin" jam --dim 2 --n 8 --pressure 1e-2 --out "$tmp/j3.h5" --xyz "$tmp/j.xyz"
[ ! -e "$tmp/j3.h5" ] && ok || bad "jam refused for --xyz wrote --out"
expect 2 "j4.h5: is also .*j4.h5, an input or another output" "$bin" jam --dim 2 --n 8 --pressure 1e-2 --out "$tmp/j4.h5" --xyz "$tmp/j4.h5"
expect 0 "" "$bin" jam --dim 2 --n 8 --pressure 1e-2 --out "$tmp/j.h5" --force
expect 2 "exists \(give --force" "$bin" sweep --dim 2 --n 8 --pressures 2 --pmin 1e-3 --pmax 1e-2 --out "$tmp/j.h5"
printf '0 0 0.5\n1 1 0.5\n' > "$tmp/two.txt"
"$bin" minimize --init "$tmp/two.txt" --box 3 --out "$tmp/m.h5" > /dev/null && ok || bad "minimize --out"
expect 2 "m.h5: exists" "$bin" minimize --init "$tmp/two.txt" --box 3 --out "$tmp/m.h5"
expect 2 "the directory '.*nodir' does not exist" "$bin" run --out "$tmp/nodir/s.h5"
[ ! -e "$tmp/nodir" ] && ok || bad "run created a missing directory"
$py -c "import h5py,sys; g=h5py.File('$tmp/m.h5')['packing']; sys.exit(0 if g.attrs['protocol'] in ('minimize', b'minimize') and g['positions'].shape==(2,2) else 1)" && ok || bad "minimize record"
# One convention by default everywhere: the paper's.
for c in anisotropy crystals moduli sweep random-tensors tessellate design; do
    grep -q -- "--convention arg (=paper)" "$tmp/help_$c.txt" && ok || bad "$c: --convention default is not paper"
done

echo "cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
