#!/usr/bin/env bash
# The rows of docs/REPRODUCTION.md that this script regenerates: each row's command, its JSON or
# HDF5 data, its PNG (by a tools/ script) and its numbers, collected in OUT/numbers.md; every number
# is checked against a loose band around the value the document states (exit 1 if one leaves it).
#
# usage: tools/reproduce.sh [--quick|--full] [BUILD_DIR=build] [OUT_DIR=out/reproduce]
#   --quick (default): small sizes, a few minutes at most (CI runs it: tests/tools/reproduce);
#   --full: the sizes of docs/REPRODUCTION.md (its run time is stated there).
# Rows: crystal database (Fig. 2a, gray), crystal spring networks (Fig. 2a, red; Appendix D),
# random tensors (Fig. 2a shaded; Appendix E), A^U and the stability split of a 3D PBC ensemble
# (Appendices C and E), the empty FLEX voxel (Fig. 1c). The other rows of the document name their
# own tools (not yet here).
set -euo pipefail
mode=quick
if [[ ${1:-} == --quick || ${1:-} == --full ]]; then
    mode=${1#--}
    shift
fi
build=${1:-build}
out=${2:-out/reproduce}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/.." && pwd)
bin=${GRANVOX_BIN:-$build/cli/granvox}
py=/usr/bin/python3
[[ -x $bin ]] || { echo "reproduce.sh: $bin not built" >&2; exit 2; }
mkdir -p "$out"
start=$(date +%s)
numbers="$out/numbers.md"
failed=0
echo "| row | quantity | granvox ($mode) | band checked |" > "$numbers"
echo "|---|---|---|---|" >> "$numbers"

# check ROW QUANTITY VALUE LO HI: a row of numbers.md; fails the run when VALUE is outside [LO, HI]
check() {
    local verdict
    verdict=$($py -c "import sys; v, lo, hi = map(float, sys.argv[1:]); print('in' if lo <= v <= hi else 'OUT')" "$3" "$4" "$5")
    echo "| $1 | $2 | $3 | [$4, $5] $verdict |" >> "$numbers"
    if [[ $verdict != in ]]; then
        echo "reproduce.sh: $1, $2 = $3 outside [$4, $5]" >&2
        failed=1
    fi
}
# field FILE EXPR: a number from a JSON file (j is the parsed document)
field() { $py -c "import json, sys; j = json.load(open(sys.argv[1])); print($2)" "$1"; }

# --- Fig. 2a, gray squares: the 1181 DFT tensors
"$bin" crystals --json "$src/data/crystals_2015.json.gz" > "$out/crystals.json"
check "Fig. 2a DFT crystals" "mean A_G" "$(field "$out/crystals.json" "j['A_G']['mean']")" 0.14 0.16
check "Fig. 2a DFT crystals" "mean A_C" "$(field "$out/crystals.json" "j['A_C']['mean']")" 0.085 0.10

# --- Fig. 2a, red triangles; Appendix D: the crystal spring networks
if [[ $mode == quick ]]; then
    cn_args=(--limit 40 --pressures 0,1e-3)
else
    cn_args=()
fi
"$bin" crystal-networks --structures "$src/data/crystal_networks_2015.json.gz" \
    --dft "$src/data/crystals_2015.json.gz" "${cn_args[@]}" --json > "$out/crystal_networks.json"
$py "$here/plot_crystal_networks.py" "$out/crystal_networks.json" --png "$out/crystal_networks.png" \
    > "$out/crystal_networks.txt"
rigid="j['summary']['subsets']['rigid']"
check "App. D networks" "rigid networks, mean A_G (p = 0)" \
    "$(field "$out/crystal_networks.json" "$rigid['networks'][0]['A_G']['mean']")" 0.09 0.16
check "App. D networks" "rigid networks, mean A_C (p = 0)" \
    "$(field "$out/crystal_networks.json" "$rigid['networks'][0]['A_C']['mean']")" 0.04 0.09
check "App. D networks" "largest change of a rigid network's A_G over p" \
    "$(field "$out/crystal_networks.json" "j['summary']['max_change_over_pressures_rigid']['A_G']")" 0 0.02
if [[ $mode == full ]]; then
    check "App. D networks" "rigid networks of 452" \
        "$(field "$out/crystal_networks.json" "j['summary']['verdicts'].get('rigid', 0)")" 170 170
    # the open choices (docs/REPRODUCTION.md's table): bond rule, stiffness rule, supercell size
    for variant in "--bonds intersection" "--stiffness equal" "--bonds intersection --stiffness equal" \
                   "--copies 3"; do
        name=$(echo "$variant" | tr -d ' -')
        # shellcheck disable=SC2086
        "$bin" crystal-networks --structures "$src/data/crystal_networks_2015.json.gz" \
            --dft "$src/data/crystals_2015.json.gz" $variant --json > "$out/crystal_networks_$name.json"
        $py "$here/plot_crystal_networks.py" "$out/crystal_networks_$name.json" \
            --compare "$out/crystal_networks.json" > "$out/crystal_networks_$name.txt"
    done
    check "App. D networks" "rigid networks of 452, 3^3 cells" \
        "$(field "$out/crystal_networks_copies3.json" "j['summary']['verdicts'].get('rigid', 0)")" 165 175
    worst=$(sed -n 's/.*largest relative difference of C \([^;]*\);.*/\1/p' "$out/crystal_networks_copies3.txt")
    check "App. D networks" "largest relative difference of C, 2^3 against 3^3 cells (rigid in both)" \
        "$worst" 0 1e-11
fi

# --- Fig. 2a shaded, Appendix E: random cubic + triclinic tensors
if [[ $mode == quick ]]; then
    rt_args=(--per-delta 2000 --deltas 5)
else
    rt_args=(--per-delta 100000 --deltas 11)
fi
"$bin" random-tensors --dim 3 "${rt_args[@]}" --delta-min 1e-5 --delta-max 1e5 --seed 1 \
    --out "$out/random_tensors.h5" --force --json > "$out/random_tensors.json"
$py "$here/plot_random_tensors.py" "$out/random_tensors.h5" "$out/random_tensors.png" > /dev/null
# A cubic tensor of N(0, 1) constants is stable when C44 > 0 (probability 1/2) and C11 > C12,
# C11 > -2 C12 (the wedge from -atan(1/2) to pi/4 of the (C11, C12) plane, 0.19879): 0.099397,
# within 4 standard errors of the sample (quick: 2000 tensors, 0.0067; full: 1e5, 0.00095)
if [[ $mode == quick ]]; then band=(0.072 0.127); else band=(0.0956 0.1032); fi
check "App. E random tensors" "stable fraction, delta = 1e-5 (cubic; closed form 0.0994)" \
    "$(field "$out/random_tensors.json" "j['deltas'][0]['stable_fraction']")" "${band[@]}"
check "App. E random tensors" "stable fraction, delta = 1e5 (triclinic)" \
    "$(field "$out/random_tensors.json" "j['deltas'][-1]['stable_fraction']")" 0 0.001

# --- Appendix C (A^U) and Appendix E (stable against indefinite tensors): a 3D PBC ensemble
if [[ $mode == quick ]]; then
    ens='"n": [16], "seeds": {"first": 1, "count": 6}, "pressures": {"min": 1e-7, "max": 1e-2, "count": 12}'
else
    ens='"n": [16, 32, 64, 128], "seeds": {"first": 1, "count": 50}, "pressures": {"min": 1e-7, "max": 1e-2, "count": 30}'
fi
echo "{\"dimension\": 3, \"boundary\": \"pbc\", $ens}" > "$out/stability_run.json"
"$bin" run "$out/stability_run.json" --out "$out/stability_run.h5" --force --threads 2 --json \
    > "$out/stability_run_summary.json"
$py "$here/plot_stability.py" "$out/stability_run.h5" --random "$out/random_tensors.h5" \
    --au-png "$out/universal_index.png" --stability-png "$out/stability.png" \
    --json "$out/stability.json" > "$out/stability.txt"
check "App. C A^U" "fraction of packings with C indefinite, p N^2 < 0.1" \
    "$(field "$out/stability.json" "min(b['indefinite_fraction'] for b in j['appendix_C'] if b['pN2_log10_hi'] <= -1)")" 0.99 1
check "App. C A^U" "median of 5 G_V/G_R + K_V/K_R - 6, lowest p N^2 (negative: C indefinite)" \
    "$(field "$out/stability.json" "j['appendix_C'][0]['median_A_U_all']")" -1e7 -10
# every positive-definite cubic tensor has A_G < 0.6547 (the C44 -> 0 limit; tests/tensor/anisotropy)
check "App. E random tensors" "largest A_G of the stable ones, delta = 1e-5 (bound 0.6547)" \
    "$(field "$out/stability.json" "j['appendix_E_random']['stable']['max_A_G']")" 0.4 0.6548
check "App. E random tensors" "largest A_G of the indefinite ones, delta = 1e-5" \
    "$(field "$out/stability.json" "j['appendix_E_random']['indefinite']['max_A_G']")" 10 1e12
check "App. E packings" "largest A_G of the indefinite ones, 0.3 < p N^2 < 3" \
    "$(field "$out/stability.json" "j['appendix_E_packings']['indefinite']['max_A_G']")" 1 1e12

# --- Fig. 1c: the empty FLEX voxel's zero modes
"$bin" voxel-modes --dim 3 --json > "$out/voxel_modes.json"
$py "$here/plot_voxel_modes.py" "$out/voxel_modes.json" "$out/voxel_modes_3d.png" > /dev/null
check "Fig. 1c FLEX voxel" "zero modes (6 rigid + 1 shear)" \
    "$(field "$out/voxel_modes.json" "j['zero_modes']")" 7 7

elapsed=$(($(date +%s) - start))
echo "reproduce.sh --$mode: $elapsed s; numbers in $numbers, figures in $out"
cat "$numbers"
exit $failed
