#!/usr/bin/env bash
# The floors of include/granvox (docs/DESIGN.md, "Floors"): a header includes headers of its own
# floor or of lower ones only; every folder has a floor. A backward include that must stay for a
# while goes in ALLOWED (none now), and the test fails when it disappears, so that the list
# shrinks with the code. granvox/instances.hpp is the top floor: the heavy
# headers include it in the compiled-instances mode only (#if defined(GRANVOX_COMPILED_INSTANCES)).
set -u
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/include/granvox"
declare -A floor=(
    [core]=0
    [tensor]=1 [potential]=1 [linalg]=1
    [boundary]=2
    [neighbour]=3
    [energy]=4
    [scene]=5
    [minimize]=6 [analysis]=6
    [elastic]=7
    [packing]=8 [model]=8
    [io]=9
    [workflow]=10
)
ALLOWED=()
pass=0 fail=0
seen=()
for dir in "$root"/*/; do
    d=$(basename "$dir")
    if [ -z "${floor[$d]+x}" ]; then echo "FAIL: include/granvox/$d/ has no floor"; fail=$((fail + 1)); continue; fi
    for h in "$dir"*.hpp; do
        name="$d/$(basename "$h")"
        while read -r inc; do
            t=${inc%%/*}
            [ "$inc" = "instances.hpp" ] && continue
            [ "$inc" = "version.hpp" ] && continue # generated, includes nothing
            if [ -z "${floor[$t]+x}" ]; then echo "FAIL: $name includes $inc, a folder without a floor"; fail=$((fail + 1)); continue; fi
            if [ "${floor[$t]}" -gt "${floor[$d]}" ]; then
                edge="$name -> $inc"
                allowed=0
                for a in "${ALLOWED[@]}"; do [ "$a" = "$edge" ] && allowed=1; done
                if [ $allowed = 1 ]; then seen+=("$edge"); pass=$((pass + 1))
                else echo "FAIL: $edge (floor ${floor[$d]} includes floor ${floor[$t]})"; fail=$((fail + 1)); fi
            else
                pass=$((pass + 1))
            fi
        done < <(grep -o '#include "granvox/[^"]*"' "$h" | sed 's|#include "granvox/||; s|"$||')
    done
done
# granvox/instances.hpp is included only under the compiled-instances guard.
for h in "$root"/*/*.hpp; do
    if grep -q '#include "granvox/instances.hpp"' "$h"; then
        if grep -B4 '#include "granvox/instances.hpp"' "$h" | grep -q 'defined(GRANVOX_COMPILED_INSTANCES)'; then pass=$((pass + 1))
        else echo "FAIL: $h includes granvox/instances.hpp outside the compiled-instances mode"; fail=$((fail + 1)); fi
    fi
done
for a in "${ALLOWED[@]}"; do
    found=0
    for s in "${seen[@]}"; do [ "$s" = "$a" ] && found=1; done
    if [ $found = 1 ]; then pass=$((pass + 1)); else echo "FAIL: '$a' is gone: remove it from ALLOWED"; fail=$((fail + 1)); fi
done
echo "floors: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
