#!/usr/bin/env bash
# Speed of `granvox run` (docs/BENCHMARKS.md, "Ensemble runs"): members per hour of the embedded
# default configuration for 1 and 2 threads and 2 MPI ranks of 1 thread (when mpirun is there;
# three alternating repeats), and the cost of one 3D
# PBC member (30 pressures from 1e-7 to 1e-2, C at each) against N on one thread, jammed with
# PROTOCOL (fast or enthalpy; the default configuration keeps its own, fast).
#   usage: tools/bench_run.sh [BUILD=build] [NMAX=512] [PROTOCOL=fast] [NMIN=16]
set -euo pipefail
build=${1:-build}
nmax=${2:-512}
protocol=${3:-fast}
nmin=${4:-16}
bin="$build/cli/granvox"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
summary() { /usr/bin/python3 -c "import json,sys; j=json.load(sys.stdin); print(j['members'], j['seconds'])"; }
mpi=(env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -np 2)
echo "# default configuration: workers members seconds members_per_hour"
for rep in 1 2 3; do
    for t in 1 2 r2; do
        rm -rf "$work/d.h5" "$work/d.h5.parts"
        if [ "$t" = r2 ]; then
            command -v mpirun > /dev/null || continue
            read -r m s < <("${mpi[@]}" "$bin" run --out "$work/d.h5" --json | summary)
            /usr/bin/python3 -c "print('2 ranks', $m, $s, round(3600 * $m / $s))"
        else
            read -r m s < <("$bin" run --out "$work/d.h5" --threads "$t" --json | summary)
            /usr/bin/python3 -c "print('$t thread(s)', $m, $s, round(3600 * $m / $s))"
        fi
    done
done
echo "# 3D PBC member, 30 pressures: N members seconds seconds_per_member (threads)"
for n in 16 32 64 128 256 512 1024 2048; do
    [ "$n" -gt "$nmax" ] && break
    [ "$n" -lt "$nmin" ] && continue
    seeds=4
    [ "$n" -ge 256 ] && seeds=2
    printf '{"dimension": 3, "n": [%d], "seeds": {"first": 1, "count": %d},
 "pressures": {"min": 1e-7, "max": 1e-2, "count": 30}, "protocol": "%s"}\n' "$n" "$seeds" "$protocol" > "$work/c.json"
    for t in 1 2; do
        [ "$t" -eq 2 ] && [ "$n" -ne 128 ] && continue
        rm -rf "$work/s.h5" "$work/s.h5.parts"
        read -r m s < <("$bin" run "$work/c.json" --out "$work/s.h5" --threads "$t" --json | summary)
        /usr/bin/python3 -c "print($n, $m, $s, $s / $m, '($t thread(s))')"
    done
done
