#!/usr/bin/env bash
# CLI contract of issue 3: granvox jam and granvox minimize (JSON fields, HDF5 content,
# determinism, exit code 2 with a clear message for bad input).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

for c in jam minimize; do expect 0 "usage: granvox $c" "$bin" "$c" --help; done

# --- jam: 2D and 3D, both protocols; target met, force tolerance, isostatic at low p
for d in 2 3; do
    "$bin" jam --dim $d --n 32 --pressure 1e-6 --seed 3 --protocol fast --out "$tmp/j$d.h5" --xyz "$tmp/j$d.xyz" --json > "$tmp/j$d.json" && ok || bad "jam $d"
    json_check "$tmp/j$d.json" "j['N']==32 and abs(j['pressure']-1e-6)/1e-6<1e-3 and j['max_force']<=1e-14 and j['contacts']>=j['isostatic_contacts'] and 0<j['phi']<1 and j['dimension']==$d and all(k in j for k in ('energy','iterations','rattlers','seconds'))"
    head -1 "$tmp/j$d.xyz" | grep -qx 32 && ok || bad "xyz header"
done
"$bin" jam --dim 2 --n 16 --pressure 1e-4 --seed 3 --protocol paper --out "$tmp/p.h5" --json > "$tmp/p.json" && ok || bad "jam paper"
json_check "$tmp/p.json" "j['protocol']=='paper' and abs(j['pressure']-1e-4)/1e-4<1e-3"
"$bin" jam --dim 2 --n 32 --pressure 1e-6 --seed 3 --protocol fast --out "$tmp/j2b.h5" > /dev/null && ok || bad "jam again"
# Every output path is checked before the jamming (issue 31): a missing directory fails at once,
# and the --out that the jamming would have written first is not there.
expect 2 "x.xyz: cannot write: the directory '.*missing' does not exist" "$bin" jam --dim 3 --n 64 --pressure 1e-6 --seed 3 --out "$tmp/early.h5" --xyz "$tmp/missing/x.xyz"
[ ! -e "$tmp/early.h5" ] && ok || bad "jam with a bad --xyz wrote --out before failing"
expect 2 "s.h5: cannot write: the directory '.*missing' does not exist" "$bin" sweep --dim 2 --n 16 --seed 3 --out "$tmp/missing/s.h5"
expect 2 "cannot write: it is a directory" "$bin" jam --dim 2 --n 16 --pressure 1e-3 --out "$tmp"
# seeds: integers in [0, 2^63 - 1] (the files store int64); "-1" must not wrap to 2^64 - 1
expect 2 "the argument \\('-1'\\) for option '--seed' is invalid" "$bin" jam --dim 2 --n 16 --pressure 1e-3 --seed -1 --out "$tmp/neg.h5"
expect 2 "the argument \\('-2'\\) for option '--seed' is invalid" "$bin" sweep --dim 2 --n 16 --seed -2 --out "$tmp/neg.h5"
expect 2 "the argument \\('9223372036854775808'\\) for option '--seed' is invalid" "$bin" jam --dim 2 --n 16 --pressure 1e-3 --seed 9223372036854775808 --out "$tmp/neg.h5"
expect 2 "the argument \\('1.5'\\) for option '--seed' is invalid" "$bin" jam --dim 2 --n 16 --pressure 1e-3 --seed 1.5 --out "$tmp/neg.h5"
[ ! -e "$tmp/neg.h5" ] && ok || bad "a refused seed wrote its output"
"$bin" jam --dim 2 --n 16 --pressure 1e-3 --seed 9223372036854775807 --out "$tmp/bigseed.h5" --json > "$tmp/bigseed.json" && ok || bad "jam with the largest seed"
json_check "$tmp/bigseed.json" "j['seed'] == 9223372036854775807"
# the enthalpy protocol: a quench and one enthalpy minimisation; its sweep one per pressure; with
# walls refused
for d in 2 3; do
    "$bin" jam --dim $d --n 32 --pressure 1e-3 --seed 3 --protocol enthalpy --sweep 3 --sweep-max 1e-2 --out "$tmp/e$d.h5" --json > "$tmp/e$d.json" && ok || bad "jam enthalpy $d"
    json_check "$tmp/e$d.json" "j['protocol']=='enthalpy' and j['minimisations']==2 and abs(j['pressure']-1e-3)/1e-3<1e-8 and j['max_force']<=1e-14 and len(j['sweep'])==3 and all(abs(e['pressure']-e['target_pressure'])/e['target_pressure']<1e-8 and e['max_force']<=1e-14 for e in j['sweep'])"
done
$py - "$tmp/e2.h5" <<'PY' && ok || bad "enthalpy record"
import sys, h5py
g = h5py.File(sys.argv[1], 'r')['sweep/00']
p = g['protocol_parameters'].attrs
assert p['phi_quench'] == 0.86 and p['cell_scale'] == 1.0 and 'growth' not in p, dict(p)
PY
# a criterion below the round-off floor of double coordinates: the first minimisation that stalls
# within the floor is accepted, the rest stop there; JSON and text say so
"$bin" jam --dim 2 --n 8 --pressure 1e-3 --tol 1e-20 --out "$tmp/floor.h5" --json > "$tmp/floor.json" && ok || bad "jam below the round-off floor"
json_check "$tmp/floor.json" "1e-20 < j['force_floor'] < 1e-14 and j['max_force'] <= j['force_floor'] and abs(j['pressure']-1e-3)/1e-3<1e-3"
"$bin" jam --dim 2 --n 8 --pressure 1e-3 --tol 1e-20 --out "$tmp/floor2.h5" | grep -q "below the round-off floor" && ok || bad "text output: no word of the round-off floor"
$py - "$tmp/floor.h5" "$tmp/j2.h5" <<'PY' && ok || bad "force_floor in the records"
import sys, h5py
f, j = (h5py.File(p, 'r')['packing/results'].attrs for p in sys.argv[1:3])
assert 0 < f['force_floor'] < 1e-14 and f['max_force'] <= f['force_floor'], dict(f)
assert j['force_floor'] == 0, dict(j)
PY
# a stall the round-off floor does not cover (the enthalpy objective's, cell included): exit 1
# with the diagnosis and the hint, not an internal error, and no file
out=$("$bin" jam --dim 2 --n 8 --pressure 1e-3 --protocol enthalpy --tol 1e-20 --out "$tmp/stall.h5" 2>&1); rc=$?
[ $rc -eq 1 ] && grep -q "stalled: no progress in" <<<"$out" && grep -q "within the round-off floor" <<<"$out" && ! grep -q "internal error" <<<"$out" && [ ! -e "$tmp/stall.h5" ] && ok || bad "stalled jamming: exit $rc: $out"
# progress on stderr: plain lines in a log (one per pressure of a sweep), nothing with --json, a
# line rewritten in place on a terminal (script gives the command one)
"$bin" sweep --dim 2 --n 16 --pmin 1e-4 --pmax 1e-2 --pressures 3 --protocol fast --out "$tmp/pg.h5" > /dev/null 2> "$tmp/pg.err" && ok || bad "sweep for progress"
[ "$(grep -c '^granvox sweep: [123]/3 pressures, .* pressures/s, .* s left$' "$tmp/pg.err")" = 3 ] && ok || bad "sweep progress in a log: $(head -c 300 "$tmp/pg.err")"
"$bin" sweep --dim 2 --n 16 --pmin 1e-4 --pmax 1e-2 --pressures 3 --protocol fast --out "$tmp/pg.h5" --force --json > /dev/null 2> "$tmp/pgj.err" && [ ! -s "$tmp/pgj.err" ] && ok || bad "progress in --json mode: $(head -c 300 "$tmp/pgj.err")"
if command -v script > /dev/null; then
    script -qec "'$bin' jam --dim 3 --n 64 --pressure 1e-4 --protocol fast --out '$tmp/pt.h5'" /dev/null > "$tmp/pt.tty" 2>&1
    grep -q $'\r''granvox jam: minimisation [0-9]*: phi 0\.[0-9]*, p [0-9.e+-]*, [0-9]* iterations, [0-9]* s' "$tmp/pt.tty" && grep -q "^N 64 " <(tr '\r' '\n' < "$tmp/pt.tty") && ok || bad "jam progress on a terminal: $(head -c 300 "$tmp/pt.tty" | tr '\r' '|')"
    # a bar: no rate and no time left before the first item (issue 33), then both
    script -qec "'$bin' sweep --dim 2 --n 32 --pmin 1e-5 --pmax 1e-2 --pressures 3 --protocol fast --out '$tmp/pts.h5'" /dev/null > "$tmp/pts.tty" 2>&1
    tr '\r' '\n' < "$tmp/pts.tty" > "$tmp/pts.txt"
    grep -q "0/3 pressures, time left after the first" "$tmp/pts.txt" && ! grep -q "0/3 pressures, .*pressures/s" "$tmp/pts.txt" && grep -q "1/3 pressures, .* pressures/s, [0-9]* s left" "$tmp/pts.txt" && ok || bad "sweep bar on a terminal: $(head -c 400 "$tmp/pts.txt")"
else
    bad "script (bsdutils) missing: progress on a terminal untested"
fi
expect 2 "--protocol enthalpy needs --boundary pbc" "$bin" jam --dim 2 --n 8 --pressure 1e-3 --protocol enthalpy --boundary fix --out "$tmp/x.h5"
"$bin" jam --dim 2 --n 16 --pressure 1e-5 --seed 2 --protocol fast --sweep 4 --out "$tmp/s.h5" --json > "$tmp/s.json" && ok || bad "sweep"
json_check "$tmp/s.json" "len(j['sweep'])==4 and all(abs(e['pressure']-e['target_pressure'])/e['target_pressure']<1e-3 for e in j['sweep']) and abs(j['sweep'][-1]['target_pressure']-1e-2)<1e-12 and all(a['phi']<b['phi'] for a,b in zip(j['sweep'],j['sweep'][1:]))"
if $py - "$tmp/j2.h5" "$tmp/j2b.h5" "$tmp/j3.h5" "$tmp/s.h5" <<'PY'
import sys, h5py, numpy as np
a, b, c, s = (h5py.File(p, 'r') for p in sys.argv[1:5])
g = a['packing']
assert g['positions'].shape == (32, 2) and g['radius'].shape == (32,) and g['cell'].shape == (2, 2)
assert c['packing/positions'].shape == (32, 3)
txt = lambda v: v.decode() if isinstance(v, bytes) else v
assert txt(g.attrs['boundary']) == 'pbc' and txt(g.attrs['protocol']) == 'fast' and g.attrs['seed'] == 3
assert abs(g['results'].attrs['pressure'] - 1e-6) < 1e-9
assert g['protocol_parameters'].attrs['target_pressure'] == 1e-6
assert np.array_equal(g['positions'][()], b['packing/positions'][()])   # deterministic
r = g['radius'][()]
assert (r == r.min()).sum() == 16 and (r == r.max()).sum() == 16 and abs(r.max() / r.min() - 1.4) < 1e-12
assert sorted(s['sweep'].keys()) == ['00', '01', '02', '03']
PY
then ok; else bad "HDF5 content"; fi

# --- minimize: a configuration file in a periodic box
$py - "$tmp/conf.txt" <<'PY'
import sys, numpy as np
rng = np.random.default_rng(1); n = 64; L = 7.0
with open(sys.argv[1], 'w') as f:
    f.write('# box 7\n')
    for k in range(n):
        x, y = rng.uniform(0, L, 2); f.write(f'{x} {y} {0.5 if k < n // 2 else 0.7}\n')
PY
"$bin" minimize --init "$tmp/conf.txt" --box 7 --json > "$tmp/m.json" && ok || bad "minimize"
json_check "$tmp/m.json" "j['status']=='converged' and j['max_force']<=1e-14 and j['dimension']==2 and j['N']==64 and j['evaluations']>0"
"$bin" minimize --init "$tmp/conf.txt" --box 7 --minimizer lbfgs --tol 1e-12 --json > "$tmp/l.json" && ok || bad "lbfgs"
json_check "$tmp/l.json" "j['status']=='converged' and j['max_force']<=1e-12"
"$bin" minimize --init "$tmp/conf.txt" --box 7 --minimizer newton --json > "$tmp/n.json" && ok || bad "newton"
json_check "$tmp/n.json" "j['status']=='converged' and j['max_force']<=1e-14 and j['iterations']<1000"

# --- overlaps deeper than the grains' size: outside the model, refused (exit 1), nothing written
expect 1 "the jammed state at p = 0.999 has overlaps deeper than the grains' size \(overlap depth 1.33" \
    "$bin" jam --dim 2 --n 16 --pressure 1 --protocol fast --out "$tmp/deep.h5"
[ ! -e "$tmp/deep.h5" ] && ok || bad "a refused jamming left a file"
expect 1 "sweep step 2 at p = .* has overlaps deeper than the grains' size" \
    "$bin" sweep --dim 2 --n 16 --pressures 3 --pmin 1e-2 --pmax 1 --protocol fast --out "$tmp/deep.h5"
"$bin" jam --dim 2 --n 16 --pressure 1e-1 --protocol fast --json --out "$tmp/d1.h5" > "$tmp/d1.json" && ok || bad "jam at p = 0.1"
json_check "$tmp/d1.json" "0 < j['overlap_depth'] < 1"

# --- bad input: exit 2, clear message
expect 2 "even" "$bin" jam --dim 3 --n 15 --pressure 1e-4 --out "$tmp/x.h5"
expect 2 "even" "$bin" jam --dim 3 --n 1 --pressure 1e-4 --out "$tmp/x.h5"
expect 2 "pressure" "$bin" jam --dim 3 --n 16 --pressure 0 --out "$tmp/x.h5"
expect 2 "pressure" "$bin" jam --dim 3 --n 16 --pressure -1e-3 --out "$tmp/x.h5"
expect 2 "--pressure must be positive and finite, got inf" "$bin" jam --dim 3 --n 16 --pressure inf --out "$tmp/x.h5"
expect 2 "--tol must be positive and finite, got nan" "$bin" jam --dim 3 --n 16 --pressure 1e-3 --tol nan --out "$tmp/x.h5"
expect 2 "dim" "$bin" jam --dim 4 --n 16 --pressure 1e-3 --out "$tmp/x.h5"
expect 2 "boundary" "$bin" jam --dim 3 --n 16 --pressure 1e-3 --boundary box --out "$tmp/x.h5"
expect 2 "protocol" "$bin" jam --dim 3 --n 16 --pressure 1e-3 --protocol slow --out "$tmp/x.h5"
expect 2 "out" "$bin" jam --dim 3 --n 16 --pressure 1e-3
expect 2 "cannot open" "$bin" minimize --init "$tmp/none.txt" --box 5
printf '0 0 0.5\n1 1\n' > "$tmp/short.txt"
expect 2 ":2:" "$bin" minimize --init "$tmp/short.txt" --box 5
printf '0 0 0.5\n1 1 abc\n' > "$tmp/nan.txt"
expect 2 ":2:.*field 3" "$bin" minimize --init "$tmp/nan.txt" --box 5
printf '0 0 0.5\n1 1 3.0\n' > "$tmp/big.txt"
expect 2 ":2:.*does not fit" "$bin" minimize --init "$tmp/big.txt" --box 5
printf '0 0 0.5\n1 1 -0.5\n' > "$tmp/neg.txt"
expect 2 ":2:.*positive" "$bin" minimize --init "$tmp/neg.txt" --box 5
expect 2 "box" "$bin" minimize --init "$tmp/conf.txt" --box -1
expect 2 "minimizer" "$bin" minimize --init "$tmp/conf.txt" --box 7 --minimizer bfgs

echo "cli packing: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
