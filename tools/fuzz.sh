#!/usr/bin/env bash
# Fuzzes every reader of user input (fuzz/harnesses.cpp, docs/FUZZING.md): builds the harness
# program with Clang's libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer in build-fuzz/,
# then runs each target for RUNS inputs, starting from its seed corpus fuzz/corpus/<target>/
# (kept in the repository; the inputs libFuzzer adds go to build-fuzz/corpus/<target>/).
#
#   bash tools/fuzz.sh [RUNS [TARGET ...]]     RUNS default 100000; targets default all five:
#                                              config matrix_lines grain_lines hdf5 formats
#
# Prints one line per target: inputs tried, seconds, corpus size, and whether it crashed; a
# crashing input is saved as build-fuzz/crash-<target>-* (replay: GRANVOX_FUZZ_TARGET=<target>
# build-fuzz/fuzz/granvox_fuzz <file>). Exit status 1 if any target crashed.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
runs=${1:-100000}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(config matrix_lines grain_lines hdf5 formats)

gen=()
[[ -f build-fuzz/CMakeCache.txt ]] || gen=(-G Ninja)
cmake -S . -B build-fuzz "${gen[@]}" -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DGRANVOX_SANITIZE=ON -DGRANVOX_FUZZ=ON -DGRANVOX_BUILD_TESTS=OFF \
    -DGRANVOX_BUILD_EXAMPLES=OFF -DGRANVOX_BUILD_BENCH=OFF -DGRANVOX_BUILD_PYTHON=OFF \
    -DGRANVOX_BUILD_INSTANCES=OFF > build-fuzz.configure.log
rm -f build-fuzz.configure.log
cmake --build build-fuzz --target granvox_fuzz -j "${GRANVOX_JOBS:-2}"

status=0
for t in "${targets[@]}"; do
    [ -d "fuzz/corpus/$t" ] || { echo "tools/fuzz.sh: no corpus fuzz/corpus/$t" >&2; exit 2; }
    work=build-fuzz/corpus/$t
    mkdir -p "$work"
    # Stored packings are a few kB; text inputs stay short.
    # HDF5 1.10 leaks its structures of a file it refuses (docs/FUZZING.md): no leak check for
    # the hdf5 target (granvox's own leaks are checked by the other targets and the tests).
    max_len=4096 leaks=1
    [ "$t" = hdf5 ] && max_len=65536 leaks=0
    [ "$t" = formats ] && max_len=16384
    log=build-fuzz/fuzz-$t.log
    start=$(date +%s)
    set +e
    GRANVOX_FUZZ_TARGET=$t ASAN_OPTIONS=detect_leaks=$leaks \
        build-fuzz/fuzz/granvox_fuzz -runs="$runs" -max_len=$max_len -seed=1 \
        -artifact_prefix="build-fuzz/crash-$t-" -print_final_stats=1 \
        "$work" "fuzz/corpus/$t" > "$log" 2>&1
    rc=$?
    set -e
    secs=$(( $(date +%s) - start ))
    done_runs=$(grep -o 'Done [0-9]* runs' "$log" | grep -o '[0-9]*' || echo "?")
    if [ $rc -eq 0 ]; then
        echo "$t: $done_runs inputs in $secs s, corpus $(ls "$work" | wc -l) files, no crash"
    else
        status=1
        echo "$t: CRASH after $secs s (exit $rc); $log:"
        grep -E "ERROR|SUMMARY|abort|Test unit written" "$log" | head -5
    fi
done
exit $status
