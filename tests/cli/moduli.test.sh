#!/usr/bin/env bash
# CLI contract of issue 4: granvox moduli and granvox sweep (linear response against finite
# strains, both definitions named, --out keeps the packing bit for bit, the sweep file, exit code 2
# with a clear message for bad input and nothing written lost).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

for c in moduli sweep; do expect 0 "usage: granvox $c" "$bin" "$c" --help; done
"$bin" --help | grep -q "moduli" && ok || bad "moduli not listed in granvox --help"

# --- moduli: linear response against central finite strains, 2D and 3D
for d in 2 3; do
    n=$((d == 2 ? 24 : 32))
    "$bin" jam --dim $d --n $n --pressure 1e-4 --seed 5 --protocol fast --out "$tmp/j$d.h5" > /dev/null && ok || bad "jam $d"
    "$bin" moduli --in "$tmp/j$d.h5" --json > "$tmp/l$d.json" && ok || bad "moduli linear $d"
    "$bin" moduli --in "$tmp/j$d.h5" --method finite --scheme central --step 1e-6 --json > "$tmp/f$d.json" && ok || bad "moduli finite $d"
    m=$((d == 2 ? 3 : 6))
    json_check "$tmp/l$d.json" "j['method']=='linear' and j['definition']=='stress' and j['dimension']==$d and j['N']==$n and len(j['C'])==$m and all(len(r)==$m for r in j['C']) and j['C']==j['C_stress'] and j['path']=='packing' and j['stored'] is None and j['convention']=='paper'"
    json_check "$tmp/l$d.json" "all(abs(j['C_energy'][a][b]-j['C_energy'][b][a])<=1e-12*abs(j['C_energy'][0][0]) for a in range($m) for b in range($m))"
    json_check "$tmp/l$d.json" "j['eigenvalues']==sorted(j['eigenvalues']) and j['hessian_eigenvalues']==[] and j['linear_response_ok'] and j['zero_pivots']==0 and j['negative_pivots']==0 and j['rattlers']>=0 and j['contacts']>0 and j['seconds']>=0 and j['ok'] and j['max_force']<=1e-14 and j['balance_tolerance']==1e-12"
    # the Hessian's smallest eigenvalues on request (none by default: a diagnostic)
    "$bin" moduli --in "$tmp/j$d.h5" --hessian-eigenvalues 4 --json > "$tmp/h$d.json" && ok || bad "moduli --hessian-eigenvalues $d"
    json_check "$tmp/h$d.json" "len(j['hessian_eigenvalues'])==4 and j['hessian_eigenvalues']==sorted(j['hessian_eigenvalues']) and j['hessian_eigenvalues'][0]>0 and j['C']==json.load(open('$tmp/l$d.json'))['C']"
    # off force balance (every coordinate moved by up to 1e-3): refused, exit 2 and a message on
    # stderr, by either method (issue 31: one rule; it was exit 0 with ok false, and finite
    # strain reported an eigenvalue of -1e4); a larger --balance-tol accepts it, and says so
    cp "$tmp/j$d.h5" "$tmp/o$d.h5"
    $py - "$tmp/o$d.h5" <<'PY'
import h5py, numpy, sys
with h5py.File(sys.argv[1], 'r+') as f:
    x = f['packing/positions']
    x[...] = x[...] + 1e-3 * numpy.random.default_rng(3).uniform(-1, 1, x.shape)
PY
    expect 2 "granvox moduli: .*o$d.h5: packing 'packing' is not at force balance \(max \|dU/dx\| = .* > 1.0e-12\): C holds at force balance only; relax the packing first, or accept it with a larger --balance-tol" "$bin" moduli --in "$tmp/o$d.h5" --json
    expect 2 "is not at force balance" "$bin" moduli --in "$tmp/o$d.h5" --method finite --json
    "$bin" moduli --in "$tmp/o$d.h5" --json > /dev/null 2>&1; [ $? -eq 2 ] && ok || bad "moduli off balance $d: not exit 2"
    "$bin" moduli --in "$tmp/o$d.h5" --balance-tol 1 --json > "$tmp/o1$d.json" && ok || bad "moduli --balance-tol $d"
    json_check "$tmp/o1$d.json" "not any(f.startswith('off force balance') for f in j['flags']) and j['balance_tolerance']==1"
    json_check "$tmp/l$d.json" "(j['negative_eigenvalues']>0)==any('boundary-stabilised' in f for f in j['flags']) and (j['negative_eigenvalues']>0)==(j['eigenvalues'][0]<0)"
    json_check "$tmp/l$d.json" "all(k in j for k in ('A_G','A_C','A_U','G_DC','B_DC','min_eigenvalue','asymmetry_stress','factorisation_note')) and j['min_eigenvalue']==j['eigenvalues'][0] and j['voigt_order']==$([ $d = 2 ] && echo "['xx','yy','xy']" || echo "['xx','yy','zz','yz','xz','xy']")"
    json_check "$tmp/f$d.json" "j['method']=='finite' and j['scheme']=='central' and j['step']==1e-6 and j['relaxations']==2*$m and j['finite_strain_ok'] and j['worst_force']<=1e-14 and j['finite_vs_linear']<1e-5"
    # the two JSON outputs agree to 1e-5 relative, both definitions
    if $py - "$tmp/l$d.json" "$tmp/f$d.json" <<'PY'
import json, sys
l, f = (json.load(open(p)) for p in sys.argv[1:3])
for key in ('C_stress', 'C_energy'):
    a, b = l[key], f[key]
    scale = max(abs(v) for r in a for v in r)
    err = max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb)) / scale
    assert err < 1e-5, (key, err)
PY
    then ok; else bad "linear and finite C disagree in ${d}D"; fi
    "$bin" moduli --in "$tmp/j$d.h5" --definition energy --json > "$tmp/e$d.json" && ok || bad "energy $d"
    json_check "$tmp/e$d.json" "j['definition']=='energy' and j['C']==j['C_energy']"
done
# --factorisation: each one built gives the same C; the JSON names the one used
"$bin" moduli --in "$tmp/j3.h5" --factorisation simplicial --json > "$tmp/fs.json" && ok || bad "--factorisation simplicial"
json_check "$tmp/fs.json" "j['factorisation']=='simplicial' and max(abs(a-b) for ra, rb in zip(j['C'], json.load(open('$tmp/l3.json'))['C']) for a, b in zip(ra, rb)) <= 1e-11*abs(j['C'][0][0])"
if "$bin" moduli --in "$tmp/j3.h5" --factorisation supernodal --json > "$tmp/fn.json" 2> "$tmp/fn.err"; then
    json_check "$tmp/fn.json" "j['factorisation']=='supernodal' and max(abs(a-b) for ra, rb in zip(j['C'], json.load(open('$tmp/fs.json'))['C']) for a, b in zip(ra, rb)) <= 1e-11*abs(j['C'][0][0])"
else
    grep -q "built without CHOLMOD" "$tmp/fn.err" && ok || bad "--factorisation supernodal: $(cat "$tmp/fn.err")"
fi
# text output names method and definition
"$bin" moduli --in "$tmp/j3.h5" > "$tmp/t.txt" && ok || bad "text"
grep -q "^method: linear" "$tmp/t.txt" && grep -q "^definition: stress" "$tmp/t.txt" && grep -q "^convention: paper" "$tmp/t.txt" && grep -q "^seconds:" "$tmp/t.txt" && ok || bad "text output: $(cat "$tmp/t.txt")"
# one field table: JSON, text and HDF5 carry the same field names
"$bin" moduli --in "$tmp/j3.h5" --method finite --json > "$tmp/tf.json" && "$bin" moduli --in "$tmp/j3.h5" --method finite > "$tmp/tf.txt" && ok || bad "finite text/json"
$py - "$tmp/tf.json" "$tmp/tf.txt" <<'PY' && ok || bad "text and JSON fields differ"
import json, sys, re
j = json.load(open(sys.argv[1]))
text = {m.group(1) for m in re.finditer(r'^([A-Za-z_]+):', open(sys.argv[2]).read(), re.M)}
extra = {'command', 'in', 'path', 'model', 'potential', 'boundary', 'stored'}  # the header line
assert set(j) - extra == text, (set(j) - extra) ^ text
PY

# --- --out: adds <path>/moduli/<method>, keeps everything else bit for bit
cp "$tmp/j3.h5" "$tmp/orig.h5"
"$bin" moduli --in "$tmp/j3.h5" --out --json > "$tmp/o.json" && ok || bad "moduli --out"
json_check "$tmp/o.json" "j['stored']=='packing/moduli/linear'"
"$bin" moduli --in "$tmp/j3.h5" --method finite --out > /dev/null && ok || bad "moduli --out finite"
"$bin" moduli --in "$tmp/j3.h5" --out > /dev/null && ok || bad "moduli --out again"
[ ! -e "$tmp/j3.h5.partial" ] && ok || bad "partial file left"
# a full disk while the copy is made (no file may grow past 4 kB; SIGXFSZ ignored, so the write
# fails with EFBIG as on a full disk): exit 2 naming the file, no partial copy, the file intact
cp "$tmp/j3.h5" "$tmp/before_full.h5"
( trap '' XFSZ; ulimit -f 4; exec "$bin" moduli --in "$tmp/j3.h5" --out ) > /dev/null 2> "$tmp/full.err"
rc=$?
[ $rc -eq 2 ] && grep -q "granvox moduli: .*j3.h5: cannot copy" "$tmp/full.err" && ok || bad "moduli --out on a full disk: exit $rc, $(head -c 300 "$tmp/full.err")"
[ ! -e "$tmp/j3.h5.partial" ] && ok || bad "moduli --out on a full disk left $tmp/j3.h5.partial"
cmp -s "$tmp/before_full.h5" "$tmp/j3.h5" && ok || bad "moduli --out on a full disk changed the file"
# The same limit without SIGXFSZ ignored by the caller: granvox ignores it itself, so the write
# fails with a message instead of the process dying of the signal (exit 153) without one.
( ulimit -f 4; exec "$bin" moduli --in "$tmp/j3.h5" --out ) > /dev/null 2> "$tmp/full2.err"
rc=$?
[ $rc -eq 2 ] && grep -q "granvox moduli: .*j3.h5: cannot copy" "$tmp/full2.err" && ok || bad "moduli --out under ulimit -f, SIGXFSZ not ignored: exit $rc, $(head -c 300 "$tmp/full2.err")"
[ ! -e "$tmp/j3.h5.partial" ] && ok || bad "moduli --out under ulimit -f left $tmp/j3.h5.partial"
cmp -s "$tmp/before_full.h5" "$tmp/j3.h5" && ok || bad "moduli --out under ulimit -f changed the file"
if $py - "$tmp/orig.h5" "$tmp/j3.h5" "$tmp/l3.json" <<'PY'
import sys, json, h5py, numpy as np
a, b = h5py.File(sys.argv[1], 'r'), h5py.File(sys.argv[2], 'r')
lin = json.load(open(sys.argv[3]))
def walk(f):
    out = {}
    f.visititems(lambda n, o: out.__setitem__(n, o))
    return out
wa, wb = walk(a), walk(b)
assert dict(a.attrs) == dict(b.attrs)
for name, o in wa.items():                      # every original object, unchanged
    p = wb[name]
    assert dict(o.attrs).keys() == dict(p.attrs).keys(), name
    for k in o.attrs:
        assert np.array_equal(o.attrs[k], p.attrs[k]), (name, k)
    if isinstance(o, h5py.Dataset):
        assert o.dtype == p.dtype and o.shape == p.shape and o[()].tobytes() == p[()].tobytes(), name
added = sorted(set(wb) - set(wa))
assert all(n.startswith('packing/moduli') for n in added), added
m = b['packing/moduli']
assert sorted(m.keys()) == ['finite', 'linear']
g = m['linear']
assert g['C_energy'].shape == (6, 6) and g['C_stress'].shape == (6, 6) and g['eigenvalues_stress'].shape == (6,)
txt = lambda v: v.decode() if isinstance(v, bytes) else v
assert txt(g.attrs['method']) == 'linear' and txt(g.attrs['definition']) == 'stress'
assert txt(m['finite'].attrs['scheme']) == 'forward' and m['finite'].attrs['step'] == 1e-9
assert np.array_equal(g['C_stress'][()], np.array(lin['C_stress']))
PY
then ok; else bad "--out changed the packing or wrote the wrong group"; fi
# the packing is still readable by granvox after --out
"$bin" moduli --in "$tmp/j3.h5" --json > "$tmp/r.json" && ok || bad "reread"
json_check "$tmp/r.json" "j['C']==json.load(open('$tmp/l3.json'))['C']"

# --- bad input: exit 2, a clear message, the file untouched
cp "$tmp/j3.h5" "$tmp/keep.h5"
expect 2 "no such file" "$bin" moduli --in "$tmp/none.h5"
printf 'not hdf5\n' > "$tmp/junk.h5"
expect 2 "not an HDF5 file" "$bin" moduli --in "$tmp/junk.h5"
"$bin" random-tensors --dim 2 --per-delta 2 --deltas 2 --out "$tmp/rt.h5" > /dev/null && ok || bad "random-tensors"
expect 2 "no packing" "$bin" moduli --in "$tmp/rt.h5"
expect 2 "no packing group 'sweep/00'" "$bin" moduli --in "$tmp/j3.h5" --path sweep/00
expect 2 "not a packing" "$bin" moduli --in "$tmp/j3.h5" --path packing/results
expect 2 "--balance-tol must be a positive force" "$bin" moduli --in "$tmp/j3.h5" --balance-tol 0
expect 2 "dimension 3.*--dim 2" "$bin" moduli --in "$tmp/j3.h5" --dim 2 --out
expect 2 "--method" "$bin" moduli --in "$tmp/j3.h5" --method exact --out
expect 2 "--definition" "$bin" moduli --in "$tmp/j3.h5" --definition strain --out
expect 2 "--step" "$bin" moduli --in "$tmp/j3.h5" --method finite --step 0 --out
expect 2 "--step" "$bin" moduli --in "$tmp/j3.h5" --method finite --step -1e-9 --out
expect 2 "--scheme" "$bin" moduli --in "$tmp/j3.h5" --method finite --scheme backward --out
expect 2 "--tol" "$bin" moduli --in "$tmp/j3.h5" --method finite --tol 0 --out
expect 2 "--factorisation" "$bin" moduli --in "$tmp/j3.h5" --factorisation dense --out
expect 2 "in" "$bin" moduli
cmp -s "$tmp/j3.h5" "$tmp/keep.h5" && [ ! -e "$tmp/j3.h5.partial" ] && ok || bad "a failed moduli run changed the file"
$py - "$tmp/j3.h5" "$tmp/dim4.h5" <<'PY'
import sys, shutil, h5py, numpy as np
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], 'a') as f:
    f['packing'].attrs['dimension'] = np.int64(4)
PY
expect 2 "dimension 4" "$bin" moduli --in "$tmp/dim4.h5"
# one NaN grain coordinate: refused, naming the dataset and the entry (it used to drop the grain
# silently and report "ok": true)
$py - "$tmp/j3.h5" "$tmp/nan.h5" <<'PY'
import sys, shutil, h5py, numpy as np
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], 'a') as f:
    f['packing/positions'][7, 2] = np.nan
PY
expect 2 "dataset 'positions' has a non-finite value \(nan\) at \[7, 2\]" "$bin" moduli --in "$tmp/nan.h5"

# --- sweep: 3 pressures, every packing stored with both definitions
"$bin" sweep --dim 2 --n 16 --seed 2 --pressures 3 --protocol fast --out "$tmp/s.h5" --json > "$tmp/s.json" && ok || bad "sweep"
json_check "$tmp/s.json" "j['command']=='sweep' and len(j['sweep'])==3 and j['method']=='linear' and j['definition']=='stress' and abs(j['sweep'][0]['target_pressure']-1e-7)<1e-20 and abs(j['sweep'][-1]['target_pressure']-1e-2)<1e-15 and all(abs(e['pressure']-e['target_pressure'])/e['target_pressure']<1e-3 for e in j['sweep']) and all(abs(e['pN2']-e['pressure']*256)<=1e-12*e['pN2'] for e in j['sweep']) and all(k in j['sweep'][0] for k in ('phi','contacts','rattlers','G_DC','A_G','A_C','min_eigenvalue','linear'))"
"$bin" moduli --in "$tmp/s.h5" --path sweep/01 --json > "$tmp/s1.json" && ok || bad "moduli of a sweep entry"
expect 2 "--path sweep/00" "$bin" moduli --in "$tmp/s.h5"
if $py - "$tmp/s.h5" "$tmp/s.json" "$tmp/s1.json" <<'PY'
import sys, json, h5py, numpy as np
f = h5py.File(sys.argv[1], 'r')
s, s1 = json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
txt = lambda v: v.decode() if isinstance(v, bytes) else v
assert txt(f.attrs['command']) == 'sweep' and f.attrs['dimension'] == 2 and f.attrs['n_pressures'] == 3
assert sorted(f['sweep'].keys()) == ['00', '01', '02']
for k, e in enumerate(s['sweep']):
    g = f['sweep/%02d' % k]
    assert g['positions'].shape == (16, 2)
    assert list(g['moduli'].keys()) == ['linear']
    m = g['moduli/linear']
    assert m['C_stress'].shape == (3, 3) and m['C_energy'].shape == (3, 3)
    assert np.array_equal(m['C_stress'][()], np.array(e['linear']['C_stress']))
    assert m.attrs['min_eigenvalue'] == e['min_eigenvalue']
c = np.array(s1['C_stress']); ref = f['sweep/01/moduli/linear/C_stress'][()]
assert np.abs(c - ref).max() <= 1e-10 * np.abs(ref).max()
PY
then ok; else bad "sweep file content"; fi
"$bin" sweep --dim 3 --n 16 --seed 2 --pressures 2 --pmin 1e-4 --protocol fast --method finite --out "$tmp/s3.h5" > "$tmp/s3.txt" && ok || bad "sweep finite"
[ "$(grep -vc '^#' "$tmp/s3.txt")" -eq 2 ] && grep -q "finite_vs_linear" "$tmp/s3.txt" && ok || bad "sweep text: $(cat "$tmp/s3.txt")"
$py -c "import h5py; f=h5py.File('$tmp/s3.h5','r'); assert all(sorted(f['sweep/%02d/moduli'%k].keys())==['finite','linear'] for k in range(2))" && ok || bad "sweep finite groups"
cp "$tmp/s.h5" "$tmp/s.before"
expect 2 "--pmax" "$bin" sweep --dim 2 --n 16 --pmin 1e-2 --pmax 1e-3 --out "$tmp/s.h5"
expect 2 "--pressures" "$bin" sweep --dim 2 --n 16 --pressures 0 --out "$tmp/s.h5"
expect 2 "--method" "$bin" sweep --dim 2 --n 16 --method exact --out "$tmp/s.h5"
expect 2 "--step" "$bin" sweep --dim 2 --n 16 --method finite --step 0 --out "$tmp/s.h5"
expect 2 "even" "$bin" sweep --dim 2 --n 15 --out "$tmp/s.h5"
expect 2 "dim" "$bin" sweep --dim 4 --n 16 --out "$tmp/s.h5"
expect 2 "out" "$bin" sweep --dim 2 --n 16
cmp -s "$tmp/s.h5" "$tmp/s.before" && ok || bad "a failed sweep changed its output file"

echo "cli moduli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
