#!/usr/bin/env bash
# The paper's Fig. 3a in DIM dimensions: a periodic packing of N grains at p_t = 1e-7 and a
# tessellation of 2^D different FIX voxels of N / 2^D grains each (exterior vertices held,
# interior ones free), each with its first contact change under TEST (compress | shear)
# highlighted (granvox jam, tessellate, rearrangements; tools/plot_contacts.py draws them).
#
# usage: tools/contact_picture.sh BUILD_DIR OUT_DIR [DIM=2] [N=256] [TEST=shear] [SEED=1]
set -euo pipefail
usage="usage: contact_picture.sh BUILD_DIR OUT_DIR [DIM=2] [N=256] [TEST=shear] [SEED=1]"
build=${1:?$usage}
out=${2:?$usage}
dim=${3:-2}
n=${4:-256}
test=${5:-shear}
seed=${6:-1}
bin="$build/cli/granvox"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
[[ -x "$bin" ]] || { echo "contact_picture.sh: $bin not built" >&2; exit 2; }
voxels=$((1 << dim))
if (( n % (2 * voxels) != 0 )); then
    echo "contact_picture.sh: N must be a multiple of $((2 * voxels))" >&2
    exit 2
fi
mkdir -p "$out"
jam=(--dim "$dim" --pressure 1e-7 --protocol fast --minimizer newton --force)  # OUT may hold an earlier picture's files
"$bin" jam "${jam[@]}" --n "$n" --seed "$seed" --out "$out/pbc.h5" > /dev/null
library=()
assign=()
for ((k = 0; k < voxels; ++k)); do
    "$bin" jam "${jam[@]}" --n $((n / voxels)) --boundary fix --seed $((100 * seed + k)) \
        --out "$out/voxel_$k.h5" > /dev/null
    library+=(--library "$out/voxel_$k.h5")
    assign+=("$k")
done
# The tessellation to a max force of 1e-13: its interior vertex's force cannot be resolved below
# ~2e-14 (docs/PHYSICS.md section 4.5).
"$bin" tessellate "${library[@]}" --n 2 --assign "$(IFS=,; echo "${assign[*]}")" --tol 1e-13 \
    --out "$out/tess.h5" --force > /dev/null
"$bin" rearrangements --in "$out/pbc.h5" --test "$test" --json > "$out/pbc_$test.json"
"$bin" rearrangements --in "$out/tess.h5" --path tessellation --test "$test" --tol 1e-13 --json \
    > "$out/tess_$test.json"
/usr/bin/python3 "$here/plot_contacts.py" "$out/contacts_${dim}d_$test.png" \
    "$out/pbc.h5:packing" "$out/pbc_$test.json" "$out/tess.h5:tessellation" "$out/tess_$test.json"
