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
# Ninja for new build trees: it compiles a program's objects while the libraries it links are
# still being built (make waits for them). An existing tree keeps its generator.
generator() { [[ -f "$1/CMakeCache.txt" ]] || echo "-GNinja"; }

bash scripts/setup.sh
stamp "setup"

echo "=== [1/2] Release build (build/, -Werror): library instances, tests, CLI, examples, benchmarks ==="
cmake -S . -B build $(generator build) \
    -DCMAKE_BUILD_TYPE=Release \
    -DGRANVOX_WERROR=ON
cmake --build build -j "$jobs"
stamp "Release build"
ctest --test-dir build --output-on-failure -j "$jobs"
stamp "Release tests"

echo "=== [2/2] Sanitizer build (build-asan/, ASan+UBSan): the unit tests ==="
# What the sanitizers need: the library's unit tests (the CLI, examples and benchmarks only call
# it; the Release tree tests them). -O1 without -DNDEBUG keeps assertions (and eigen_assert) on
# and still runs quickly; -g1 (line tables) is all a sanitizer report needs and compiles in half
# the time of -g. Clang compiles this tree in three quarters of GCC's time (docs/BENCHMARKS.md);
# its warnings are not errors here, since the GCC tree above enforces the warning set.
asan_cxx=()
if command -v clang++ > /dev/null; then
    asan_cxx=(-DCMAKE_CXX_COMPILER=clang++ -DGRANVOX_WERROR=OFF)
else
    asan_cxx=(-DGRANVOX_WERROR=ON)
fi
cmake -S . -B build-asan $(generator build-asan) \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DGRANVOX_SANITIZE=ON \
    "${asan_cxx[@]}" \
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
