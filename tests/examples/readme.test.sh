#!/usr/bin/env bash
# The README's library section shows examples/00_tour.cpp, which CI compiles and runs (the test
# examples/series checks its output): the C++ block under "## Library" must be that file, byte
# for byte, so that the README never shows code that does not compile.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../cli/common.sh"
awk '/^## Library/ { lib = 1; next } /^## / { lib = 0 }
     lib && /^```cpp$/ { inside = 1; next } inside && /^```$/ { exit }
     inside { print }' "$src/README.md" > "$tmp/readme.cpp"
if [ ! -s "$tmp/readme.cpp" ]; then
    bad "README.md has no \`\`\`cpp block under ## Library"
elif diff -u "$src/examples/00_tour.cpp" "$tmp/readme.cpp" > "$tmp/diff"; then
    ok
else
    bad "README.md's library block differs from examples/00_tour.cpp (update the README):"
    cat "$tmp/diff"
fi
echo "readme: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
