#!/usr/bin/env bash
# CLI contract of the design search (issue 11): granvox design searches a library of FIX voxel
# packings for the largest A_G or A_C or a target C, in 2D and 3D; the design is never worse than
# the best homogeneous tessellation; a target only one homogeneous tessellation reaches is found
# (2D);
# the best design is stored and granvox moduli reads it back; the progress line appears when
# asked and not otherwise; bad input exits 2 with a message and writes nothing. Also runs
# examples/design small.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

expect 0 "usage: granvox design" "$bin" design --help
small="--generations 10 --refine-population 4 --refine-generations 2 --candidates 2 --sample 3 --exhaustive 0"
for d in 2 3; do
    for seed in 1 2 3; do
        "$bin" jam --dim $d --n 12 --pressure 6.944444e-3 --boundary fix --protocol fast \
            --minimizer newton --seed $seed --out "$tmp/lib$d-$seed.h5" > /dev/null && ok || bad "jam library $d $seed"
    done
    lib="--library $tmp/lib$d-1.h5 --library $tmp/lib$d-2.h5 --library $tmp/lib$d-3.h5"
    [ $d = 2 ] && lib2="$lib"
    cells=$((d == 2 ? 4 : 8))
    "$bin" design $lib $small --json --out "$tmp/d$d.h5" > "$tmp/d$d.json" 2> "$tmp/d$d.err" && ok || bad "design ${d}D"
    json_check "$tmp/d$d.json" "j['dimension']==$d and j['voxels']==$cells and j['library']==3 and j['usable_packings']==3 and len(j['best_assignment'])==$cells and j['best_score']>=j['homogeneous_score'] and len(set(j['homogeneous_assignment']))==1 and j['sample_simulated']==3 and j['simulations']>=4 and j['surrogate_evaluations']>=10 and len(j['top_designs'])==min(5, j['simulations']) and j['objective']=='A_G' and math.isclose(j['best_A_G'], j['best_score'])"
    # not a terminal, no --progress: nothing on stderr
    [ ! -s "$tmp/d$d.err" ] && ok || bad "design ${d}D wrote to stderr: $(head -c 300 "$tmp/d$d.err")"
    # the stored best design: granvox moduli gives its C
    "$bin" moduli --in "$tmp/d$d.h5" --path tessellation --json > "$tmp/r$d.json" && ok || bad "moduli of the stored design ${d}D"
    if $py - "$tmp/d$d.json" "$tmp/r$d.json" "$tmp/d$d.h5" <<'PY'
import sys, json, h5py, numpy as np
t, r = (json.load(open(p)) for p in sys.argv[1:3])
a, b = np.array(t['best_C']), np.array(r['C_stress'])
assert np.linalg.norm(a - b) <= 1e-9 * np.linalg.norm(a), (a, b)
g = h5py.File(sys.argv[3], 'r')['tessellation']
assert g.attrs['lattice'] == 2 and list(g['design']['best_assignment'][()]) == t['best_assignment']
PY
    then ok; else bad "stored design ${d}D"; fi
    [ $d = 3 ] && continue # the rest in 2D only: the same code, a quarter of the time
    # A_C with a freed exterior vertex, the progress line forced on
    "$bin" design $lib $small --objective A_C --free-exterior 1 --free-seed 2 --progress always \
        --json > "$tmp/c$d.json" 2> "$tmp/c$d.err" && ok || bad "design A_C ${d}D"
    json_check "$tmp/c$d.json" "j['objective']=='A_C' and j['free_exterior']==1 and j['best_score']>=j['homogeneous_score']"
    grep -q "granvox design: refine" "$tmp/c$d.err" && grep -q "granvox design: surrogate" "$tmp/c$d.err" && ok || bad "no progress line ${d}D"
    # A target: the C of packing 0's homogeneous tessellation (its voxel's exactly; the design
    # scales every packing onto packing 0's voxel), every entry
    "$bin" tessellate $lib --n 2 --pick 0 --json > "$tmp/h$d.json" && ok || bad "tessellate ${d}D"
    target=$($py -c "
import json; C = json.load(open('$tmp/h$d.json'))['moduli']['C_stress']
print(','.join('C%d%d=%.17g' % (m + 1, n + 1, C[m][n]) for m in range(len(C)) for n in range(len(C))))")
    "$bin" design $lib $small --objective target --target "$target" --json > "$tmp/t$d.json" && ok || bad "design target ${d}D"
    json_check "$tmp/t$d.json" "j['homogeneous_assignment']==[0]*$cells and -1e-9<=j['best_score']<=0 and j['objective']=='target'"
done

# Every assignment of the 2D library (3^4 = 81) when the budget allows: the true optimum, and
# tessellate --assign of it gives the same C bit for bit (one scale rule for both routes)
"$bin" design $lib2 --exhaustive 100 --json > "$tmp/e.json" && ok || bad "design exhaustive"
json_check "$tmp/e.json" "j['search']=='exhaustive' and j['space']==81 and j['simulations']==81 and j['simulated_share']==1 and j['sample_simulated']==81 and j['best_score']>=j['homogeneous_score'] and j['best_score']>=j['surrogate_best_score'] and j['unusable_packings']==[] and all(isinstance(a, int) for a in j['best_assignment'])"
best=$($py -c "import json; print(','.join(map(str, json.load(open('$tmp/e.json'))['best_assignment'])))")
"$bin" tessellate $lib2 --n 2 --assign "$best" --json > "$tmp/e-t.json" && ok || bad "tessellate the exhaustive optimum"
json_check "$tmp/e.json" "j['best_C']==json.load(open('$tmp/e-t.json'))['moduli']['C_stress']"
# the genetic route's design is one tessellate --assign away too, bit for bit
best=$($py -c "import json; print(','.join(map(str, json.load(open('$tmp/d2.json'))['best_assignment'])))")
"$bin" tessellate $lib2 --n 2 --assign "$best" --json > "$tmp/g-t.json" && ok || bad "tessellate the genetic design"
json_check "$tmp/d2.json" "j['search']=='genetic' and j['space']==81 and j['simulated_share']<1 and j['best_C']==json.load(open('$tmp/g-t.json'))['moduli']['C_stress']"
# positive definite only: either a design whose C is, or exit 2 saying none scores
"$bin" design $lib2 --exhaustive 100 --positive-definite --json > "$tmp/pd.json" 2> "$tmp/pd.err"; code=$?
if [ $code = 0 ]; then
    json_check "$tmp/pd.json" "j['best_min_eigenvalue'] > 0"
else
    [ $code = 2 ] && grep -q "no simulated tessellation scores" "$tmp/pd.err" && ok || bad "positive definite: exit $code $(cat "$tmp/pd.err")"
fi

# n^D beyond 2: a 3x3 tessellation of the 2D library (one free interior vertex per inner corner)
"$bin" design --library "$tmp/lib2-1.h5" --library "$tmp/lib2-2.h5" --n 3 $small --json > "$tmp/n3.json" && ok || bad "design 3x3"
json_check "$tmp/n3.json" "j['voxels']==9 and len(j['best_assignment'])==9 and j['best_score']>=j['homogeneous_score']"

# --- bad input: exit 2, a message, nothing written
lib="--library $tmp/lib2-1.h5 --library $tmp/lib2-2.h5"
expect 2 "--objective must be" "$bin" design $lib --objective A_X
expect 2 "d.h5: cannot write: the directory '.*missing' does not exist" "$bin" design $lib --out "$tmp/missing/d.h5"
expect 2 "--objective target needs --target" "$bin" design $lib --objective target
expect 2 "--target goes with --objective target" "$bin" design $lib --target C11=1
expect 2 "is not C<m><n>=<value> with m, n in 1..3" "$bin" design $lib --objective target --target C44=1
expect 2 "is not C<m><n>=<value>" "$bin" design $lib --objective target --target C11=x
expect 2 "twice" "$bin" design $lib --objective target --target C11=1,C11=2
expect 2 "--n must lie in 1 .. 8" "$bin" design $lib --n 0
expect 2 "--progress must be" "$bin" design $lib --progress sometimes
expect 2 "--population and --refine-population must be >= 3" "$bin" design $lib --population 2
expect 2 "--population and --refine-population must be >= 3" "$bin" design $lib --refine-population 1
expect 2 "--candidates must be >= 1" "$bin" design $lib --candidates 0
expect 2 "--sample, --top, --free-exterior, --exhaustive >= 0" "$bin" design $lib --sample -1
expect 2 "--sample, --top, --free-exterior, --exhaustive >= 0" "$bin" design $lib --top -1
expect 2 "--exhaustive >= 0" "$bin" design $lib --exhaustive -1
expect 2 "the argument \('-1'\) for option '--seed' is invalid" "$bin" design $lib --seed -1
expect 2 "the argument \('-3'\) for option '--free-seed' is invalid" "$bin" design $lib --free-seed -3
expect 2 "ends with a comma" "$bin" design $lib --objective target --target C11=1,
expect 2 "--flex-plane" "$bin" design $lib --flex-plane zz
expect 2 "convention" "$bin" design $lib --convention x
expect 2 "dimension|2D packings" "$bin" design $lib --dim 3
expect 2 "cannot free 99 of 8" "$bin" design $lib $small --free-exterior 99 --out "$tmp/no.h5"
[ ! -e "$tmp/no.h5" ] && ok || bad "a failed design left a file"
"$bin" jam --dim 2 --n 8 --pressure 1e-3 --protocol fast --seed 1 --out "$tmp/pbc.h5" > /dev/null && ok || bad "jam pbc"
expect 2 "voxel packings" "$bin" design --library "$tmp/pbc.h5"
# a voxel of another shape: refused, the file named
"$bin" jam --dim 2 --n 12 --pressure 6.944444e-3 --boundary fix --angles 75 --protocol fast \
    --minimizer newton --seed 1 --out "$tmp/rh.h5" > /dev/null 2>&1 && ok || bad "jam a 75-degree voxel"
expect 2 "rh.h5.*another shape" "$bin" design $lib --library "$tmp/rh.h5"
expect 2 "rh.h5.*another shape" "$bin" tessellate $lib --library "$tmp/rh.h5" --n 2 --assign 0,0,2,0
# a library that mixes shapes still tessellates each shape (its first packing of it sets the voxel)
"$bin" tessellate $lib --library "$tmp/rh.h5" --n 2 --assign 2,2,2,2 --json > "$tmp/rh-t.json" && ok || bad "tessellate the 75-degree voxel of a mixed library"

# --- examples/design (built next to the CLI): the paper's three pressures, small
ex="$(dirname "$bin")/../examples/design"
if [ -x "$ex" ]; then
    for d in 2 3; do
        # 2D: the 81 assignments enumerated; 3D: 6561, the genetic route
        "$ex" $d 12 1 A_G 0 2 0 $((d == 2 ? 100 : 0)) > "$tmp/x$d.csv" 2> "$tmp/x$d.err" && ok || bad "example design ${d}D: $(cat "$tmp/x$d.err")"
        if $py - "$tmp/x$d.csv" $d <<'PY'
import sys, csv, math
r = list(csv.DictReader(open(sys.argv[1])))
d = int(sys.argv[2])
assert len(r) >= 4 and all(e['D'] == str(d) for e in r), r
assert all(len(e['assignment'].split()) == 2 ** d for e in r), r
s = [float(e['score']) for e in r]
assert s == sorted(s, reverse=True), s   # best first
PY
        then ok; else bad "example design ${d}D output"; fi
        grep -q "library of 3 packings" "$tmp/x$d.err" && grep -q "best homogeneous" "$tmp/x$d.err" && ok || bad "example design ${d}D summary"
        grep -q "$([ $d = 2 ] && echo "an exhaustive search of 81" || echo "a genetic search of 6561")" "$tmp/x$d.err" && ok || bad "example design ${d}D search: $(tail -1 "$tmp/x$d.err")"
    done
    expect 2 "need DIM" "$ex" 4
else
    bad "examples/design not built next to $bin"
fi

echo "design CLI: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
