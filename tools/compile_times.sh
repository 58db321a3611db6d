#!/usr/bin/env bash
# Where the compile time goes: a fresh build tree with every compilation timed, then one line a
# translation unit (seconds, object), slowest first, and the totals.
#   usage: bash tools/compile_times.sh [BUILD_DIR] [extra cmake -D options...]
#   GRANVOX_JOBS  parallel build jobs (default 2)
# BUILD_DIR (default build-times) is wiped first. docs/BENCHMARKS.md quotes its output.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dir=${1:-build-times}
shift || true
jobs=${GRANVOX_JOBS:-2}
cd "$repo"
rm -rf "$dir"
mkdir -p "$dir"
log="$repo/$dir/compile-times.log"
launcher="$repo/$dir/time-compile.sh"
cat > "$launcher" <<LAUNCH
#!/usr/bin/env bash
# Runs one compilation and appends "seconds object" to $log.
out=""; prev=""
for a in "\$@"; do [[ "\$prev" == "-o" ]] && out="\$a"; prev="\$a"; done
start=\$(date +%s.%N)
"\$@"; rc=\$?
end=\$(date +%s.%N)
echo "\$(echo "\$end - \$start" | bc) \$out" >> "$log"
exit \$rc
LAUNCH
chmod +x "$launcher"
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER_LAUNCHER="$launcher" "$@" > /dev/null
start=$(date +%s)
cmake --build "$dir" -j "$jobs" > "$dir/build.log" 2>&1
wall=$(( $(date +%s) - start ))
sort -rn "$log" | awk '{sub(/^CMakeFiles\//, "", $2); sub(/\.dir\//, ": ", $2); printf "%7.1f  %s\n", $1, $2}'
awk -v wall="$wall" -v jobs="$jobs" '{s += $1} END {printf "%d translation units, %.0f s of compilation, %d s wall with %d jobs\n", NR, s, wall, jobs}' "$log"
