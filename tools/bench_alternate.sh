#!/usr/bin/env bash
# Old against new: the benchmarks of two builds alternated in one shell loop, so that both see
# the same machine state (issue 30's no-slowdown check; docs/BENCHMARKS.md, "Scenes from term
# values"). Prints every run, then the medians and new/old ratios.
#
# usage: tools/bench_alternate.sh OLD_BUILD_DIR NEW_BUILD_DIR [ROUNDS=3]
#   each BUILD_DIR has bench/bench_forces, bench/bench_jam and bench/bench_moduli (an optimised
#   tree, e.g. cmake -B build-old -DCMAKE_BUILD_TYPE=Release in a worktree of the old commit).
# Runs: bench_forces 1024 (ROUNDS times each), bench_jam 3 1024 1e-4 5 fast (2 times each),
# bench_moduli 2,3 1024 1e-4 1 linear (ROUNDS times each), one core.
set -euo pipefail
old=${1:?old build dir}; new=${2:?new build dir}; rounds=${3:-3}
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for r in $(seq "$rounds"); do
    for t in old new; do
        b=$old; [ "$t" = new ] && b=$new
        echo "== $t forces round $r"; "$b/bench/bench_forces" 1024 | head -2
    done
done | tee -a "$log"
for r in 1 2; do
    for t in old new; do
        b=$old; [ "$t" = new ] && b=$new
        echo "== $t jam round $r"; "$b/bench/bench_jam" 3 1024 1e-4 5 fast
    done
done | tee -a "$log"
for r in $(seq "$rounds"); do
    for t in old new; do
        b=$old; [ "$t" = new ] && b=$new
        echo "== $t moduli round $r"; OMP_NUM_THREADS=1 "$b/bench/bench_moduli" 2,3 1024 1e-4 1 linear
    done
done | tee -a "$log"
/usr/bin/python3 - "$log" <<'PY'
import re, sys, statistics as st
cur, data = None, {}
for l in open(sys.argv[1]):
    m = re.match(r'== (old|new) (\w+) round (\d+)', l)
    if m:
        cur = (m.group(1), m.group(2)); continue
    if cur is None:
        continue
    add = lambda k, v: data.setdefault((cur[0], k), []).append(v)
    if cur[1] == 'forces':
        m = re.match(r'D=(\d) N=1024.*energy\+gradient ([\d.]+) us', l)
        if m: add('forces %sD us' % m.group(1), float(m.group(2)))
    elif cur[1] == 'jam':
        m = re.match(r'D=3 N=1024 seed=(\d+): ([\d.]+) s, \d+ steps, (\d+) iterations, ([\d.]+) us', l)
        if m:
            add('jam 3D s', float(m.group(2))); add('jam 3D us/iteration', float(m.group(4)))
            add('jam 3D iterations', int(m.group(3)))
    elif cur[1] == 'moduli':
        t = l.split(',')
        if len(t) > 10 and t[1] == '1024':
            add('moduli %sD %s ms' % (t[0], t[7]), float(t[9]) * 1e3)
for k in sorted({k for _, k in data}):
    o, n = data.get(('old', k)), data.get(('new', k))
    if not o or not n:
        continue
    print(f"{k:34s} old {st.median(o):10.3f}  new {st.median(n):10.3f}  new/old {st.median(n) / st.median(o):.3f}")
print('same iteration counts:', data.get(('old', 'jam 3D iterations')) == data.get(('new', 'jam 3D iterations')))
PY
