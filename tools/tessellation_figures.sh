#!/usr/bin/env bash
# The tessellation data of the paper's Fig. 5 (3D, 2x2x2 tessellations of FIX cubic voxels with
# N_i = 12 grains, p N^2 = 10^-0.25, 1, 10^0.25): per pressure a library of SEEDS voxel
# packings, each tessellated homogeneously (a), PAIRS layered pairs drawn without replacement (b),
# and FREE_SEEDS tessellations per packing with 6 exterior vertices freed (c); then the figure and
# counts from tools/plot_tessellations.py. One job per pressure, JOBS at a time; the elapsed time
# of the whole run is printed at the end (docs/BENCHMARKS.md, "Tessellations").
#
# usage: tools/tessellation_figures.sh BUILD_DIR OUT_DIR [SEEDS=500] [PAIRS=2000] [FREE_SEEDS=10]
#        [JOBS=2] [DIM=3]
#   The paper's sizes are the defaults; DIM=2 runs the same in 2D (2x2 squares).
set -euo pipefail
usage="usage: tessellation_figures.sh BUILD_DIR OUT_DIR [SEEDS] [PAIRS] [FREE_SEEDS] [JOBS] [DIM]"
build=${1:?$usage}
out=${2:?$usage}
seeds=${3:-500}
pairs=${4:-2000}
free_seeds=${5:-10}
jobs=${6:-2}
dim=${7:-3}
ex="$build/examples/tessellation"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
[[ -x "$ex" ]] || { echo "tessellation_figures.sh: $ex not built" >&2; exit 2; }
mkdir -p "$out"
start=$(date +%s)
free=6
[[ $dim == 2 ]] && free=2 # a 2x2 tessellation has 8 exterior vertices
for pn2 in 0.5623413252 1 1.7782794100; do
    echo "$pn2"
done | xargs -P "$jobs" -I{} sh -c \
    "'$ex' $dim 12 {} $seeds $free $free_seeds $pairs > '$out/tess_${dim}d_{}.csv' 2> '$out/tess_${dim}d_{}.log'"
echo "tessellation_figures.sh: $(( $(date +%s) - start )) s for the three pressures"
cat "$out"/tess_${dim}d_*.log
/usr/bin/python3 "$here/plot_tessellations.py" "$out/tessellations_${dim}d.png" "$out"/tess_${dim}d_*.csv
