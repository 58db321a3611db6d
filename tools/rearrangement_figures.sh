#!/usr/bin/env bash
# The first contact changes of the paper's Fig. 3b,c and their 2D counterpart: per dimension and
# boundary, SEEDS packings at p_t = 1e-7 of each N (PBC and FIX cubic: 3D N = 16 ... 512, 2D
# N = 16 ... 1024 periodic and ... 512 in walls, where N = 1024 cannot be relaxed to 1e-14 in
# doubles, docs/PHYSICS.md section 4.5; tessellations of 2^D different FIX voxels of N_i grains
# each, 3D N_i = 8 ... 32, 2D 8 ... 64, so that both reach the paper's N = 256, with their
# interior vertices free (tess) or held (tess-held)),
# through examples/rearrangements (compression, shear at fixed volume, shear at fixed pressure);
# then the figure, the table and the fits from tools/plot_rearrangements.py. One job per
# dimension and boundary, JOBS at a time; each job's elapsed time is in its log, the whole run's
# at the end (docs/BENCHMARKS.md, "Rearrangements").
#
# usage: tools/rearrangement_figures.sh BUILD_DIR OUT_DIR [SEEDS=8] [JOBS=2] [SIZES=paper|small]
#   small: N up to 64 (tessellations of N_i = 8, and 16 in 2D), for a check in a minute.
set -euo pipefail
usage="usage: rearrangement_figures.sh BUILD_DIR OUT_DIR [SEEDS] [JOBS] [SIZES=paper|small]"
build=${1:?$usage}
out=${2:?$usage}
seeds=${3:-8}
jobs=${4:-2}
sizes=${5:-paper}
ex="$build/examples/rearrangements"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
[[ -x "$ex" ]] || { echo "rearrangement_figures.sh: $ex not built" >&2; exit 2; }
case "$sizes" in
paper)
    n3="16 32 64 128 256 512"; n2="16 32 64 128 256 512 1024"; n2f="16 32 64 128 256 512"
    t3="8 16 32"; t2="8 16 32 64" ;;
small)
    n3="16 32 64"; n2="16 32 64"; n2f=$n2; t3="8"; t2="8 16" ;;
*) echo "$usage" >&2; exit 2 ;;
esac
mkdir -p "$out"
start=$(date +%s)
# longest first: 3D periodic, then 3D walls, tessellations and 2D. The example exits 1 when it
# left packings out (each named in its log) and 2 or more on a usage error or a crash: reported.
export ex out seeds
# shellcheck disable=SC2016
printf '%s\n' "3 pbc $n3" "3 fix $n3" "3 tess $t3" "3 tess-held $t3" "2 pbc $n2" "2 fix $n2f" \
    "2 tess $t2" "2 tess-held $t2" |
    xargs -P "$jobs" -L 1 bash -c 'd=$0 b=$1 s=$(date +%s); shift
        "$ex" "$d" "$b" 1e-7 "$seeds" "$@" > "$out/rearr_${d}d_$b.csv" 2> "$out/rearr_${d}d_$b.log"
        rc=$?
        log="$out/rearr_${d}d_$b.log"
        echo "rearrangement_figures.sh: $(( $(date +%s) - s )) s, exit $rc" >> "$log"
        [ "$rc" -le 1 ] || echo "rearrangement_figures.sh: ${d}D $b exited $rc, see its log" >&2'
echo "rearrangement_figures.sh: $(( $(date +%s) - start )) s for all eight runs"
cat "$out"/rearr_*.log
/usr/bin/python3 "$here/plot_rearrangements.py" "$out/rearrangements.png" "$out"/rearr_*.csv
