#!/usr/bin/env bash
# granvox run (issue 15): a configured ensemble into one store; the same numbers, bit for bit,
# for 1 and 2 threads and for a run killed with SIGKILL at 20 random moments and resumed; a store
# or parts of another configuration refused and left untouched; bad configurations refused with
# the field named.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

cat > "$tmp/c.json" <<'EOF'
{"dimension": 2, "n": [8, 12, 16], "seeds": {"first": 1, "count": 3},
 "pressures": {"min": 1e-4, "max": 1e-2, "count": 3}, "protocol": "fast",
 "minimizer": {"name": "fire2"}}
EOF

# same A B: every dataset and attribute of store A equals B's, bit for bit (NaN equal to NaN),
# except timings (names with "seconds"); the same members and groups in both.
same() {
    $py - "$1" "$2" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], 'r'), h5py.File(sys.argv[2], 'r')
def attrs(x, y, where):
    assert sorted(x.attrs) == sorted(y.attrs), (where, sorted(x.attrs), sorted(y.attrs))
    for k in x.attrs:
        if 'seconds' in k:
            continue
        u, v = x.attrs[k], y.attrs[k]
        if isinstance(u, (bytes, str)):
            assert u == v, (where, k, u, v)
        else:
            assert np.array_equal(np.asarray(u), np.asarray(v), equal_nan=True), (where, k, u, v)
count = [0]
def walk(x, y, where):
    attrs(x, y, where)
    assert sorted(x) == sorted(y), (where, sorted(x), sorted(y))
    for k in x:
        if isinstance(x[k], h5py.Group):
            walk(x[k], y[k], where + '/' + k)
        elif 'seconds' not in k:
            u, v = x[k][()], y[k][()]
            if isinstance(u, np.ndarray) and u.dtype.kind == 'f':
                assert np.array_equal(u, v, equal_nan=True), (where, k)
            else:
                assert np.array_equal(np.asarray(u), np.asarray(v)), (where, k)
            count[0] += 1
walk(a, b, '')
assert len(a['members']) == 9 and count[0] > 100, (len(a['members']), count[0])
PY
}

# --- an uninterrupted run, and the same with 2 threads
"$bin" run "$tmp/c.json" --out "$tmp/a.h5" --json > "$tmp/a.json" 2> "$tmp/a.err" && ok || bad "run: $(cat "$tmp/a.err")"
json_check "$tmp/a.json" "j['members'] == 9 and j['computed'] == 9 and j['failed'] == 0 and j['complete']"
[ ! -e "$tmp/a.h5.parts" ] && [ ! -e "$tmp/a.h5.partial" ] && ok || bad "parts or partial store left behind"
[ ! -s "$tmp/a.err" ] && ok || bad "--json printed progress on stderr: $(cat "$tmp/a.err")"
"$bin" run "$tmp/c.json" --out "$tmp/t.h5" --threads 2 --json > /dev/null && ok || bad "run --threads 2"
same "$tmp/a.h5" "$tmp/t.h5" && ok || bad "1 and 2 threads differ"
$py - "$tmp/a.h5" <<'PY' && ok || bad "store contents"
import sys, json, h5py
f = h5py.File(sys.argv[1], 'r')
cfg = json.loads(f.attrs['config'])
assert cfg['n'] == [8, 12, 16] and cfg['pressures']['count'] == 3 and f.attrs['n_failed'] == 0
assert f.attrs['granvox_version'] and f.attrs['command'] in ('run', b'run')
m = f['members/N000012_seed000002']
assert m.attrs['status'] in ('ok', b'ok') and m.attrs['n_pressures'] == 3
p = m['p002']
assert abs(p['results'].attrs['pressure'] / 1e-2 - 1) < 1e-3
assert p['moduli/linear/C'].shape == (3, 3) and p['positions'].shape == (12, 2)
assert 'A_G' in p['moduli/linear'].attrs or 'A_G' in p['moduli/linear']
PY

# --- killed with SIGKILL at 20 random moments, resumed each time, then finished. Each moment is
# uniform in [0, W]; W starts at T/5 (T: the uninterrupted run) and adapts to the machine's load:
# halved when the run had finished before its kill, doubled when a kill found no new member
# done. A kill counts as mid-run when some but not all members were done at that moment.
seconds=$($py -c "import json; print(json.load(open('$tmp/a.json'))['seconds'])")
window=$($py -c "print(max($seconds / 5, 0.01))")
RANDOM=15
kills=0 midway=0 before=0
for i in $(seq 1 20); do
    "$bin" run "$tmp/c.json" --out "$tmp/k.h5" --resume --json > /dev/null 2>&1 &
    pid=$!
    sleep "$($py -c "print($RANDOM / 32768 * $window + 0.002)")"
    if kill -9 "$pid" 2> /dev/null; then hit=1; kills=$((kills + 1)); else hit=0; fi
    wait "$pid" 2> /dev/null
    done_now=$(ls "$tmp/k.h5.parts" 2> /dev/null | grep -c '\.h5$')
    [ "$done_now" -gt 0 ] && [ "$done_now" -lt 9 ] && midway=$((midway + 1))
    if [ "$hit" -eq 0 ] || [ -e "$tmp/k.h5" ]; then
        window=$($py -c "print($window / 2)")
        [ -e "$tmp/k.h5" ] && { rm -rf "$tmp/k.h5" "$tmp/k.h5.parts"; before=0; continue; }
    elif [ "$done_now" -le "$before" ]; then
        window=$($py -c "print($window * 2)")
    fi
    before=$done_now
done
"$bin" run "$tmp/c.json" --out "$tmp/k.h5" --resume --json > "$tmp/k.json" && ok || bad "final resume"
json_check "$tmp/k.json" "j['complete']"
[ "$midway" -ge 5 ] && ok || bad "only $midway of 20 kills ($kills hit a live process) came mid-run"
echo "run: $kills kills, $midway mid-run"
same "$tmp/a.h5" "$tmp/k.h5" && ok || bad "killed and resumed run differs from the uninterrupted one"
[ ! -e "$tmp/k.h5.parts" ] && [ ! -e "$tmp/k.h5.partial" ] && ok || bad "parts left after the resumed run"

# --- resuming a complete store: nothing to do; without --resume: refused
expect 0 "complete" "$bin" run "$tmp/c.json" --out "$tmp/a.h5" --resume
expect 2 "exists" "$bin" run "$tmp/c.json" --out "$tmp/a.h5"

# --- another configuration: refused, store and parts untouched
sed 's/"count": 3}, "protocol"/"count": 4}, "protocol"/' "$tmp/c.json" > "$tmp/c5.json"
before=$(sha256sum "$tmp/a.h5" | cut -d' ' -f1)
expect 2 "another configuration" "$bin" run "$tmp/c5.json" --out "$tmp/a.h5" --resume
[ "$(sha256sum "$tmp/a.h5" | cut -d' ' -f1)" = "$before" ] && ok || bad "store changed"
# an unfinished run (--max-members: a time-limited job) refuses another configuration too
"$bin" run "$tmp/c.json" --out "$tmp/u.h5" --max-members 3 --json > "$tmp/u.json" && ok || bad "--max-members"
json_check "$tmp/u.json" "not j['complete'] and j['computed'] == 3 and j['remaining'] == 6"
[ "$(ls "$tmp/u.h5.parts" | grep -c '\.h5$')" -eq 3 ] && [ ! -e "$tmp/u.h5" ] && ok || bad "parts after --max-members"
parts_before=$(cat "$tmp/u.h5.parts"/*.h5 | sha256sum)
expect 2 "another configuration" "$bin" run "$tmp/c5.json" --out "$tmp/u.h5" --resume
[ "$(cat "$tmp/u.h5.parts"/*.h5 | sha256sum)" = "$parts_before" ] && ok || bad "parts changed"
expect 2 "unfinished run" "$bin" run "$tmp/c.json" --out "$tmp/u.h5"
"$bin" run "$tmp/c.json" --out "$tmp/u.h5" --resume --threads 2 --json > "$tmp/u2.json" && ok || bad "resume with 2 threads"
json_check "$tmp/u2.json" "j['complete'] and j['computed'] == 6"
same "$tmp/a.h5" "$tmp/u.h5" && ok || bad "a run in two jobs (3 members, then 6 on 2 threads) differs"

# --- the embedded default configuration parses; bad configurations name the field
"$bin" run --print-default > "$tmp/d.json" && ok || bad "--print-default"
$py -c "import json; json.load(open('$tmp/d.json'))" && ok || bad "default is not JSON"
bad_config() { # PATTERN JSON
    printf '%s' "$2" > "$tmp/bad.json"
    expect 2 "$1" "$bin" run "$tmp/bad.json" --out "$tmp/bad.h5"
    [ ! -e "$tmp/bad.h5" ] && [ ! -e "$tmp/bad.h5.parts" ] && ok || bad "bad config wrote output"
}
bad_config "field 'n'" '{"n": [7]}'
bad_config "field 'n'" '{"n": []}'
bad_config "field 'n'.*twice" '{"n": [8, 8]}'
bad_config "field 'boundary' must be pbc, fix or flex|field 'boundary' must be" '{"n": [8], "boundary": "box"}'
bad_config "field 'dimension'" '{"n": [8], "dimension": 4}'
bad_config "field 'dimension' must be an integer" '{"n": [8], "dimension": "2"}'
bad_config "field 'pressures.max'" '{"n": [8], "pressures": {"min": 1e-2, "max": 1e-3, "count": 3}}'
bad_config "field 'pressures.min'" '{"n": [8], "pressures": {"min": -1}}'
bad_config "field 'minimizer.name'" '{"n": [8], "minimizer": {"name": "sgd"}}'
bad_config "field 'moduli.method'" '{"n": [8], "moduli": {"method": "exact"}}'
bad_config "field 'sedes' is not a configuration field" '{"n": [8], "sedes": {"count": 2}}'
bad_config "field 'seeds.cont' is not" '{"n": [8], "seeds": {"cont": 2}}'
bad_config "field 'potential' must be harmonic with walls" '{"n": [8], "boundary": "fix", "potential": "hertzian"}'
bad_config "field 'shape'" '{"n": [8], "dimension": 2, "boundary": "fix", "shape": "triclinic"}'
bad_config "invalid JSON" '{"n": [8],'
bad_config "must be a JSON object" '[1, 2]'
expect 2 "cannot open" "$bin" run "$tmp/missing.json" --out "$tmp/m.h5"
expect 2 "threads" "$bin" run "$tmp/c.json" --out "$tmp/m.h5" --threads 0
expect 2 "max-members" "$bin" run "$tmp/c.json" --out "$tmp/m.h5" --max-members -1

echo "run: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
