#!/usr/bin/env bash
# Where the compile time goes: the compilations of the last build of a Ninja tree (from its
# .ninja_log), one line each, slowest first, then the totals.
#   usage: bash tools/compile_times.sh [BUILD_DIR]     (default build-check, scripts/test.sh's tree)
# docs/BENCHMARKS.md ("Compile time and CI") quotes its output for a clean `bash scripts/test.sh`.
set -euo pipefail
dir=${1:-build-check}
log="$dir/.ninja_log"
if [[ ! -f "$log" ]]; then
    echo "compile_times.sh: $log not found (a tree configured with -G Ninja and built)" >&2
    exit 2
fi
# .ninja_log v5: start_ms end_ms mtime target hash; a target rebuilt later appears again, so
# keep the last entry of each target, and only object files (links are listed as well).
awk 'NR > 1 && $4 ~ /\.o$/ { t[$4] = ($2 - $1) / 1000 } END { for (k in t) printf "%.1f %s\n", t[k], k }' "$log" |
    sort -rn | awk '{ s += $1; n += 1; name = $2; sub(/CMakeFiles\//, "", name); sub(/\.dir\//, ": ", name);
                      printf "%7.1f  %s\n", $1, name } END { printf "%d translation units, %.0f s of compilation\n", n, s }'
