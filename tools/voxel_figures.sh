#!/usr/bin/env bash
# The single-voxel data of the paper's Fig. 4 (3D: FIX cubic, rhombohedral, triclinic and FLEX,
# N = 4, 8, 12, 16, 30 pressures each, C by linear response at every one) and of the 2D
# lambda_c counts (Zhang et al., PRE 108, 034901, 2023: FIX and FLEX squares, N <= 16, against
# PBC packings with N >= 6), then the figures and counts from tools/plot_voxels.py.
#
# usage: tools/voxel_figures.sh BUILD_DIR OUT_DIR [SEEDS=250] [JOBS=2] [PBC_SEEDS=20]
#   SEEDS packings per (kind, N): 250 gives the paper's 1000 per kind. One job per (kind, N),
#   JOBS at a time; each job's CSV is written as it goes (OUT_DIR/parts), and the elapsed time of
#   the whole run is printed at the end (docs/BENCHMARKS.md, "The paper's Fig. 4 ensemble").
# Pressures: 1e-7 ... 1e-1, so p N^2 from 1.6e-6 (N = 4) to 26 (N = 16); the paper's upper end,
# p N^2 = 1e4, would need p = 40 ... 600 at these N, overlaps larger than the grains.
set -euo pipefail
build=${1:?usage: voxel_figures.sh BUILD_DIR OUT_DIR [SEEDS] [JOBS] [PBC_SEEDS]}
out=${2:?usage: voxel_figures.sh BUILD_DIR OUT_DIR [SEEDS] [JOBS] [PBC_SEEDS]}
seeds=${3:-250}
jobs=${4:-2}
pbc_seeds=${5:-20}
vox="$build/examples/voxel_ensemble"
pbc="$build/examples/pbc_ensemble"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
for exe in "$vox" "$pbc"; do
    [[ -x "$exe" ]] || { echo "voxel_figures.sh: $exe not built" >&2; exit 2; }
done
mkdir -p "$out/parts"
start=$(date +%s)

# One line per job: name and command (pressures: 30 from 1e-7 to 1e-1).
{
    for kind in fix-cubic fix-rhombohedral fix-triclinic flex-cubic; do
        for n in 16 12 8 4; do
            echo "3d_${kind}_$n $vox 3 $kind $n $seeds 30 1e-7 1e-1"
        done
    done
    for kind in fix-cubic flex-cubic; do
        for n in 16 12 8 4; do
            # 2D fixed walls: FIRE 2.0 is cheaper than Newton there (docs/BENCHMARKS.md)
            m=newton; [[ $kind == fix-* ]] && m=fire2
            echo "2d_${kind}_$n $vox 2 $kind $n $seeds 30 1e-7 1e-1 1 $m"
        done
    done
    for n in 16 12 8 6; do
        echo "2d_pbc_$n $pbc 2 $n $pbc_seeds 30 1e-7 1e-1"
    done
    for n in 32 16; do
        echo "3d_pbc_$n $pbc 3 $n $pbc_seeds 30 1e-7 1e-1"
    done
} > "$out/jobs.txt"

export out
# shellcheck disable=SC2016
xargs -P "$jobs" -L 1 bash -c 'name=$0; "$@" > "$out/parts/$name.csv" 2> "$out/parts/$name.err" \
    || echo "voxel_figures.sh: $name exited non-zero: failed members or a refused run, see $out/parts/$name.err" >&2' < "$out/jobs.txt"

# One CSV per (D, kind): the header once.
join() { # join OUT PART...
    local dest=$1
    shift
    head -n 1 "$1" > "$dest"
    for part in "$@"; do tail -n +2 "$part" >> "$dest"; done
}
for d in 3d 2d; do
    for kind in fix-cubic fix-rhombohedral fix-triclinic flex-cubic pbc; do
        parts=("$out"/parts/"${d}_${kind}"_*.csv)
        [[ -e "${parts[0]}" ]] && join "$out/${d}_${kind}.csv" "${parts[@]}"
    done
done
echo "voxel_figures.sh: data in $(( $(date +%s) - start )) s with $jobs jobs"

py=/usr/bin/python3
"$py" "$here/plot_voxels.py" "$out/fig4_3d.png" "$out"/3d_fix-*.csv "$out/3d_flex-cubic.csv" \
    --pbc "$out/3d_pbc.csv" | tee "$out/fig4_3d.txt"
"$py" "$here/plot_voxels.py" "$out/voxels_2d.png" "$out/2d_fix-cubic.csv" \
    "$out/2d_flex-cubic.csv" --pbc "$out/2d_pbc.csv" | tee "$out/voxels_2d.txt"
