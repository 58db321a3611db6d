#!/usr/bin/env bash
# CI test job: install deps, then build every target once with Clang, AddressSanitizer and
# UndefinedBehaviorSanitizer (-O1, assertions on, -Werror) and run every test on it: the unit
# tests, the CLI contract tests (so the CLI itself runs sanitized) and the install check.
# Clang, not GCC: the same tree compiles in 0.63 of GCC 12's time (docs/BENCHMARKS.md, "Compile
# time and CI"); the optimised tree of scripts/main.sh stays with the system compiler (GCC), so
# both compilers build every commit. Tests marked QUICK (tests/CMakeLists.txt) compile at -O0.
#   GRANVOX_JOBS  parallel build jobs (default 2)
# One tree, not a Release tree and a sanitizer tree: the sanitizers see everything, and the
# build is paid once (docs/BENCHMARKS.md, "Compile time and CI"). scripts/main.sh builds the
# optimised (-O3) tree, build/, for real runs and benchmarks.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
jobs=${GRANVOX_JOBS:-2}
start=$(date +%s)
stamp() { echo "=== test.sh: $1 after $(( $(date +%s) - start )) s ==="; }

bash scripts/setup.sh
stamp "setup"

# Ninja for a new tree (an existing one keeps its generator). -O1 without -DNDEBUG keeps
# assertions (and eigen_assert) on and runs quickly; -g1 (line tables) is all a sanitizer report
# needs, and compiles in half the time of -g.
gen=()
[[ -f build-check/CMakeCache.txt ]] || gen=(-G Ninja)
echo "=== build (build-check/: Clang, ASan+UBSan, -O1 -g1, -Werror): instances, tests, CLI, examples, benchmarks ==="
cmake -S . -B build-check "${gen[@]}" \
    -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DGRANVOX_QUICK_TESTS=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DGRANVOX_SANITIZE=ON \
    -DGRANVOX_WERROR=ON
cmake --build build-check -j "$jobs"
stamp "build"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-check --output-on-failure -j "$jobs"
stamp "tests"

echo "=== test.sh: all builds and tests passed ==="
