#!/usr/bin/env bash
# CI test job: install deps, then build + ctest a Release -Werror tree (everything) and an
# ASan/UBSan tree of what the sanitizers need (the library's unit tests).
#   GRANVOX_JOBS  parallel build jobs (default 2)
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
jobs=${GRANVOX_JOBS:-2}
start=$(date +%s)
stamp() { echo "=== test.sh: $1 after $(( $(date +%s) - start )) s ==="; }

bash scripts/setup.sh
stamp "setup"

echo "=== [1/2] Release build (build/, -Werror): library instances, tests, CLI, examples, benchmarks ==="
cmake -S . -B build \
    -DCMAKE_BUILD_TYPE=Release \
    -DGRANVOX_WERROR=ON
cmake --build build -j "$jobs"
stamp "Release build"
ctest --test-dir build --output-on-failure -j "$jobs"
stamp "Release tests"

echo "=== [2/2] Sanitizer build (build-asan/, ASan+UBSan, -Werror): the unit tests ==="
# -O1 -g without -DNDEBUG: assertions (and eigen_assert) stay on, and it is still quick to run.
# The CLI, examples and benchmarks are only the library's callers: the Release tree tests them.
cmake -S . -B build-asan \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DGRANVOX_SANITIZE=ON \
    -DGRANVOX_WERROR=ON \
    -DGRANVOX_BUILD_CLI=OFF \
    -DGRANVOX_BUILD_EXAMPLES=OFF \
    -DGRANVOX_BUILD_BENCH=OFF
cmake --build build-asan -j "$jobs"
stamp "sanitizer build"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j "$jobs" -L unit
stamp "sanitizer tests"

echo "=== test.sh: all builds and tests passed ==="
