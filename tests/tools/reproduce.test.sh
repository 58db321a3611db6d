#!/usr/bin/env bash
# tools/reproduce.sh --quick (docs/REPRODUCTION.md): every row it regenerates runs, writes its data
# and PNG, and its numbers stay within the bands the script checks (it exits 1 otherwise).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../cli/common.sh"
bash "$src/tools/reproduce.sh" --quick unused "$tmp/r" > "$tmp/log" 2>&1 && ok || { bad "reproduce.sh --quick"; cat "$tmp/log"; }
for f in numbers.md crystals.json crystal_networks.json crystal_networks.png random_tensors.h5 \
         random_tensors.png voxel_modes.json voxel_modes_3d.png stability_run.h5 stability.json \
         universal_index.png stability.png; do
    [ -s "$tmp/r/$f" ] && ok || bad "reproduce.sh wrote no $f"
done
grep -q "| App. D networks | rigid networks, mean A_G (p = 0) | .* in |" "$tmp/r/numbers.md" && ok || bad "numbers.md row"
echo "reproduce: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
