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
# --- 2 MPI ranks (Open MPI's mpirun; as root it needs the two ALLOW variables): the same store,
# bit for bit. The sanitizer runtime does not see Open MPI's own allocations as freed at exit:
# no leak check for these two processes.
if command -v mpirun > /dev/null; then
    mpi=(env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
         ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0" mpirun -np 2)
    "${mpi[@]}" "$bin" run "$tmp/c.json" --out "$tmp/r.h5" --json > "$tmp/r.json" 2> "$tmp/r.err" && ok || bad "mpirun -np 2 granvox run: $(tail -5 "$tmp/r.err")"
    json_check "$tmp/r.json" "j['members'] == 9 and j['computed'] == 9 and j['ranks'] == 2 and j['complete']"
    same "$tmp/a.h5" "$tmp/r.h5" && ok || bad "1 rank and 2 ranks differ"
    # 2 ranks x 2 threads, in two jobs (--max-members, then --resume): the same store again
    "${mpi[@]}" "$bin" run "$tmp/c.json" --out "$tmp/r2.h5" --threads 2 --max-members 4 --json > /dev/null 2> "$tmp/r2.err" && ok || bad "mpirun --max-members: $(tail -5 "$tmp/r2.err")"
    [ -d "$tmp/r2.h5.parts" ] && [ "$(ls "$tmp/r2.h5.parts" | wc -l)" = 4 ] && ok || bad "mpirun --max-members 4 left $(ls "$tmp/r2.h5.parts" 2>/dev/null | wc -l) parts"
    "${mpi[@]}" "$bin" run "$tmp/c.json" --out "$tmp/r2.h5" --threads 2 --resume --json > /dev/null 2> "$tmp/r2.err" && ok || bad "mpirun --resume: $(tail -5 "$tmp/r2.err")"
    same "$tmp/a.h5" "$tmp/r2.h5" && ok || bad "2 ranks x 2 threads in two jobs differ"
    # another configuration's store: every rank exits 2, the store untouched
    "${mpi[@]}" "$bin" run --out "$tmp/r.h5" --resume > /dev/null 2> "$tmp/r3.err"
    rc=$?
    [ $rc -eq 2 ] && grep -q "another configuration" "$tmp/r3.err" && ok || bad "mpirun against another configuration's store: exit $rc, $(head -3 "$tmp/r3.err")"
    same "$tmp/a.h5" "$tmp/r.h5" && ok || bad "the store changed"
else
    bad "mpirun not installed (scripts/setup.sh installs openmpi-bin): the MPI path is untested"
fi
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

# --- a full disk: no file may grow past 128 kB (ulimit -f, with SIGXFSZ ignored: writes fail with
# EFBIG, as on a full disk). The members (about 40 kB each) are written, the store (about 330 kB)
# cannot be: exit non-zero naming the failure, no store and no partial store, the parts intact;
# --resume without the limit then finishes the run, bit for bit.
( trap '' XFSZ; ulimit -f 128; exec "$bin" run "$tmp/c.json" --out "$tmp/full.h5" --json ) > /dev/null 2> "$tmp/full.err"
rc=$?
[ $rc -ne 0 ] && grep -q "granvox run: " "$tmp/full.err" && ok || bad "a full disk: exit $rc, $(head -c 300 "$tmp/full.err")"
[ ! -e "$tmp/full.h5" ] && [ ! -e "$tmp/full.h5.partial" ] && ok || bad "a full disk left a store or a partial store"
[ "$(ls "$tmp/full.h5.parts"/*.h5 2>/dev/null | wc -l)" = 9 ] && ok || bad "a full disk: $(ls "$tmp/full.h5.parts" 2>/dev/null | wc -l) parts kept, not 9"
"$bin" run "$tmp/c.json" --out "$tmp/full.h5" --resume --json > /dev/null && ok || bad "--resume after a full disk"
same "$tmp/a.h5" "$tmp/full.h5" && ok || bad "the store after a full disk differs"
# Ctrl-C (SIGINT) says how to continue, and --resume does, bit for bit; --force starts again,
# --force with --resume is refused
cat > "$tmp/slow.json" <<'EOF'
{"dimension": 3, "n": [64, 96], "seeds": {"first": 1, "count": 40},
 "pressures": {"min": 1e-5, "max": 1e-2, "count": 5}, "protocol": "fast"}
EOF
"$bin" run "$tmp/slow.json" --out "$tmp/int.h5" > /dev/null 2> "$tmp/int.err" &
pid=$!
for _ in $(seq 600); do # SIGINT once a member is written (the handler is in place by then)
    ls "$tmp/int.h5.parts"/*.h5 > /dev/null 2>&1 && break
    sleep 0.1
done
kill -INT $pid
wait $pid
rc=$?
[ $rc -eq 130 ] && [ "$(grep -c "interrupted; the finished members are kept in .*int.h5.parts: the same command with --resume continues" "$tmp/int.err")" = 1 ] && ok || bad "Ctrl-C: exit $rc, $(tail -c 300 "$tmp/int.err")"
[ ! -e "$tmp/int.h5" ] && ok || bad "an interrupted run wrote its store"
expect 2 "holds an unfinished run; --resume to continue it, --force to start again" "$bin" run "$tmp/slow.json" --out "$tmp/int.h5"
expect 2 "--force starts the run again and --resume continues it" "$bin" run "$tmp/slow.json" --out "$tmp/int.h5" --resume --force
expect 0 "" "$bin" run "$tmp/c.json" --out "$tmp/int.h5" --force --json
same "$tmp/a.h5" "$tmp/int.h5" && ok || bad "the store run again with --force differs"
[ ! -e "$tmp/int.h5.parts" ] && ok || bad "--force left the old parts"
expect 2 "exists \(the run is complete\); --resume to accept it, --force to run it again" "$bin" run "$tmp/c.json" --out "$tmp/int.h5"
echo "not a store" > "$tmp/notstore.h5"
expect 2 "notstore.h5" "$bin" run "$tmp/c.json" --out "$tmp/notstore.h5" --force
grep -q "not a store" "$tmp/notstore.h5" && ok || bad "run --force replaced a file that is not a run store"
# the same with 2 threads, where the members are written in this process: 4 members first, then
# a resumed run whose member writes all fail (no file past 16 kB): exit non-zero, the 4 parts
# intact and nothing half-written beside them; --resume without the limit finishes, bit for bit
"$bin" run "$tmp/c.json" --out "$tmp/fullt.h5" --max-members 4 --json > /dev/null && ok || bad "run --max-members 4"
( trap '' XFSZ; ulimit -f 16; exec "$bin" run "$tmp/c.json" --out "$tmp/fullt.h5" --resume --threads 2 --json ) > /dev/null 2> "$tmp/fullt.err"
rc=$?
[ $rc -ne 0 ] && grep -q "granvox run: " "$tmp/fullt.err" && ok || bad "a full disk with 2 threads: exit $rc, $(head -c 300 "$tmp/fullt.err")"
[ "$(ls "$tmp/fullt.h5.parts" | wc -l)" = 4 ] && [ "$(ls "$tmp/fullt.h5.parts"/*.h5 | wc -l)" = 4 ] && [ ! -e "$tmp/fullt.h5" ] && ok || bad "a full disk with 2 threads: parts $(ls "$tmp/fullt.h5.parts" | tr '\n' ' ')"
"$bin" run "$tmp/c.json" --out "$tmp/fullt.h5" --resume --threads 2 --json > /dev/null && ok || bad "--resume after a full disk with 2 threads"
same "$tmp/a.h5" "$tmp/fullt.h5" && ok || bad "the store after a full disk with 2 threads differs"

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
# pressures.max beyond the model: every member fails at its step whose overlaps pass the grains'
# size, its earlier pressures kept, status "failed" with why
echo '{"n": [8], "seeds": {"count": 1}, "pressures": {"min": 1e-2, "max": 1e3, "count": 3}}' > "$tmp/deep.json"
expect 0 "" "$bin" run "$tmp/deep.json" --out "$tmp/deep.h5"
$py - "$tmp/deep.h5" <<'PY' && ok || bad "a run past the model"
import sys, h5py
f = h5py.File(sys.argv[1], 'r')
m = f['members/N000008_seed000001']
why = m.attrs['diagnosis']
why = why.decode() if isinstance(why, bytes) else why
assert f.attrs['n_failed'] == 1 and m.attrs['status'] in ('failed', b'failed'), dict(m.attrs)
assert "overlaps deeper than the grains' size" in why and m.attrs['n_pressures'] == 1, why
PY
bad_config "field 'minimizer.name'" '{"n": [8], "minimizer": {"name": "sgd"}}'
bad_config "field 'moduli.method'" '{"n": [8], "moduli": {"method": "exact"}}'
bad_config "field 'sedes' is not a configuration field" '{"n": [8], "sedes": {"count": 2}}'
bad_config "field 'seeds.cont' is not" '{"n": [8], "seeds": {"cont": 2}}'
bad_config "field 'potential' must be harmonic with walls" '{"n": [8], "boundary": "fix", "potential": "hertzian"}'
bad_config "field 'shape'" '{"n": [8], "dimension": 2, "boundary": "fix", "shape": "triclinic"}'
bad_config "field 'protocol' must be fast or paper with walls" '{"n": [8], "boundary": "fix", "protocol": "enthalpy"}'
bad_config "field 'n' is given twice" '{"n": [8], "n": [16]}'
bad_config "field 'seeds.count' is given twice" '{"n": [8], "seeds": {"count": 1, "count": 2}}'
bad_config "invalid JSON" '{"n": [8],'
bad_config "invalid JSON: .*number overflow" '{"n": [8], "seeds": {"count": 1e8888}}'
bad_config "must be a JSON object" '[1, 2]'
expect 2 "cannot open" "$bin" run "$tmp/missing.json" --out "$tmp/m.h5"
expect 2 "r.h5: cannot write: the directory '.*missing' does not exist" "$bin" run "$tmp/c.json" --out "$tmp/missing/r.h5"
[ ! -e "$tmp/missing" ] && ok || bad "a run with a bad store path made something"
expect 2 "threads" "$bin" run "$tmp/c.json" --out "$tmp/m.h5" --threads 0
expect 2 "max-members" "$bin" run "$tmp/c.json" --out "$tmp/m.h5" --max-members -1

echo "run: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
