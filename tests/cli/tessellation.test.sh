#!/usr/bin/env bash
# CLI contract of issue 11 (tessellations): granvox tessellation --describe counts the shared mesh
# in 2D and 3D (the paper's 2x2x2 and 3x3x3 numbers); granvox tessellate assembles a library of
# FIX voxel packings (homogeneous, layers, a map, freed exterior vertices) or a FLEX one
# re-seated in its fitted parallelepiped, relaxes and measures it, stores it, and granvox moduli
# reads it back; bad input exits 2 with a message.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

expect 0 "usage: granvox tessellation" "$bin" tessellation --help

# --- 3D, the paper's counts (Sec. III B): xy diagonals without springs
"$bin" tessellation --describe --dim 3 --n 2 --json > "$tmp/t2.json" && ok || bad "describe 3D n=2"
json_check "$tmp/t2.json" "j['voxels']==8 and j['vertices']==27 and j['edges']==90 and j['edges_without_spring']==12 and j['facets']==72 and j['interior_vertices']==1 and j['shared_facets']==24 and j['hinges']==36 and abs(j['volume']-8)<1e-12"
"$bin" tessellation --describe --dim 3 --n 3 --json > "$tmp/t3.json" && ok || bad "describe 3D n=3"
json_check "$tmp/t3.json" "j['vertices']==64 and j['edges']==252 and j['edges_without_spring']==36 and j['facets']==216 and j['interior_vertices']==8"
# another plane and shape: the same counts (every plane has n^2 (n+1) diagonals), the volume of 8
# triclinic voxels
"$bin" tessellation --describe --dim 3 --n 2 --shape triclinic --flex-plane yz --json > "$tmp/tt.json" && ok || bad "describe triclinic"
json_check "$tmp/tt.json" "j['edges_without_spring']==12 and j['edges']==90 and 0<j['volume']<8"
# one voxel: the single voxel's mesh
"$bin" tessellation --describe --dim 3 --n 1 --json > "$tmp/t1.json" && ok || bad "describe n=1"
json_check "$tmp/t1.json" "j['vertices']==8 and j['edges']==18 and j['facets']==12 and j['hinges']==6 and j['edges_without_spring']==2 and j['shared_facets']==0"

# --- 2D, n x n: (n+1)^2 vertices, (n-1)^2 interior, 2n(n+1) segments = edges, 4n^2 hinges
for n in 1 2 3 4; do
    "$bin" tessellation --describe --dim 2 --n $n --json > "$tmp/s$n.json" && ok || bad "describe 2D n=$n"
    json_check "$tmp/s$n.json" "j['vertices']==($n+1)**2 and j['interior_vertices']==($n-1)**2 and j['facets']==2*$n*($n+1) and j['edges']==2*$n*($n+1) and j['hinges']==4*$n*$n and j['edges_without_spring']==0 and j['shared_facets']==2*$n*($n-1) and j['eps_theta']==0 and j['facet_kind']=='segment'"
done
# the text names what the JSON names (one table)
expect 0 "interior_vertices: 1" "$bin" tessellation --describe --dim 3 --n 2
expect 0 "edges_without_spring: 12" "$bin" tessellation --describe --dim 3 --n 2
expect 0 "eps_theta: 0$" "$bin" tessellation --describe --dim 2 --n 2
json_check "$tmp/t2.json" "j['facet_kind']=='triangle' and j['springs']==78 and j['eps_theta']==1 and j['eps_l']==1 and 'dihedral' in j['bending_form']"

# --- bad input
expect 2 "needs --describe" "$bin" tessellation --dim 3 --n 2
expect 2 "--n must lie in 1 .. 256" "$bin" tessellation --describe --n 0
expect 2 "--dim must be 2 or 3" "$bin" tessellation --describe --dim 4
expect 2 "the argument \\('-1'\\) for option '--seed' is invalid" "$bin" tessellate --library "$tmp/missing.h5" --seed -1
expect 2 "--shape" "$bin" tessellation --describe --dim 2 --shape triclinic
expect 2 "--flex-plane" "$bin" tessellation --describe --flex-plane ab

# --- tessellate: a library of FIX voxels from granvox jam (pN^2 = 1 at N_i = 12), both dimensions
for d in 2 3; do
    for seed in 1 2; do
        "$bin" jam --dim $d --n 12 --pressure 6.944444e-3 --boundary fix --protocol fast \
            --minimizer newton --seed $seed --out "$tmp/lib$d-$seed.h5" > /dev/null && ok || bad "jam library $d $seed"
    done
    lib="--library $tmp/lib$d-1.h5 --library $tmp/lib$d-2.h5"
    "$bin" tessellate $lib --n 2 --json --out "$tmp/h$d.h5" > "$tmp/h$d.json" && ok || bad "tessellate homogeneous ${d}D"
    cells=$((d == 2 ? 4 : 8))
    json_check "$tmp/h$d.json" "j['voxels']==$cells and j['grains']==12*$cells and j['free_vertex_count']==1 and j['interior_vertices']==1 and j['relaxed'] and j['max_force']<=1e-14 and not j['unjammed'] and j['C_difference']<1e-8 and j['moduli']['ok'] and j['assignment']==[0]*$cells"
    "$bin" tessellate $lib --n 2 --assign layers --pick 0,1 --json > "$tmp/l$d.json" && ok || bad "tessellate layers ${d}D"
    json_check "$tmp/l$d.json" "j['assignment']==[0]*($cells//2)+[1]*($cells//2) and not j['unjammed'] and len(j['library_packings'])==2 and 1e-8<j['C_difference']<0.5"
    map=$($py -c "print(','.join(str(k % 2) for k in range($cells)))")
    "$bin" tessellate $lib --n 2 --assign "$map" --json > "$tmp/m$d.json" && ok || bad "tessellate map ${d}D"
    json_check "$tmp/m$d.json" "j['assignment']==[k % 2 for k in range($cells)] and j['relaxed']"
    "$bin" tessellate $lib --n 2 --free-exterior 3 --seed 5 --json > "$tmp/f$d.json" && ok || bad "tessellate free exterior ${d}D"
    json_check "$tmp/f$d.json" "j['free_vertex_count']==4 and j['free_exterior']==3 and len(j['freed_exterior_vertices'])==3 and j['relaxed'] and isinstance(j['unjammed'], bool) and j['hold']=='exterior'"
    # every vertex held: each voxel keeps its walls, C^S is exactly the mean of the voxels'
    "$bin" tessellate $lib --n 2 --assign layers --hold all --json > "$tmp/a$d.json" && ok || bad "tessellate --hold all ${d}D"
    json_check "$tmp/a$d.json" "j['hold']=='all' and j['free_vertex_count']==0 and j['freed_exterior_vertices']==[] and j['C_difference']<1e-10 and not j['unjammed']"
    expect 2 "--free-exterior frees exterior vertices: it goes with --hold exterior, not all" \
        "$bin" tessellate $lib --n 2 --hold all --free-exterior 2
    expect 2 "--hold" "$bin" tessellate $lib --n 2 --hold some
    # read back: granvox moduli on the stored tessellation gives the same C
    "$bin" moduli --in "$tmp/h$d.h5" --path tessellation --json > "$tmp/r$d.json" && ok || bad "moduli of a stored tessellation ${d}D"
    if $py - "$tmp/h$d.json" "$tmp/r$d.json" "$tmp/h$d.h5" $d <<'PY'
import sys, json, h5py, numpy as np
t, r = (json.load(open(p)) for p in sys.argv[1:3])
a, b = np.array(t['moduli']['C_stress']), np.array(r['C_stress'])
assert np.linalg.norm(a - b) <= 1e-10 * np.linalg.norm(a), (a, b)
d = int(sys.argv[4])
g = h5py.File(sys.argv[3], 'r')['tessellation']
assert g.attrs['lattice'] == 2 and list(g['voxel_grains'][()]) == [12] * 2 ** d
assert g['vertices'].shape == (3 ** d, d) and sum(g['free_vertices'][()]) == 1
assert abs(g['tessellate'].attrs['C_difference'] - t['C_difference']) < 1e-15
# integers stay integers; the record says what the shape energy was
assert g['tessellate']['assignment'].dtype == np.int64 and list(g['tessellate']['assignment'][()]) == [0] * 2 ** d
assert g['tessellate'].attrs['free_vertex_count'] == 1 and 'free_exterior' not in g['protocol_parameters'].attrs
m = g['mesh'].attrs
assert m['eps_l'] == 1 and m['eps_theta'] == (1 if d == 3 else 0) and m['eps_a'] == 0 and m['eps_v'] == 0
form = m['bending_form'].decode() if isinstance(m['bending_form'], bytes) else m['bending_form']
assert ('dihedral' if d == 3 else 'theta0 - 1') in form
PY
    then ok; else bad "stored tessellation ${d}D"; fi
done
expect 0 "unjammed: false" "$bin" tessellate --library "$tmp/lib3-1.h5" --n 2
# a sweep file as the library: every sweep/<k> is a packing; two pressures of one packing have
# voxels of one shape and two sizes, so the upper layer is scaled onto the lower one's voxel
"$bin" sweep --dim 2 --n 12 --boundary fix --pressures 2 --pmin 1e-3 --pmax 4e-3 --seed 3 \
    --out "$tmp/sw.h5" > /dev/null && ok || bad "sweep library"
"$bin" tessellate --library "$tmp/sw.h5" --assign layers --pick 0,1 --json > "$tmp/sw.json" && ok || bad "tessellate from a sweep"
json_check "$tmp/sw.json" "j['grains']==48 and j['relaxed'] and len(j['library_packings'])==2 and 'sw.h5:sweep/' in j['library_packings'][1]"
# bad input: exit 2, a message, and nothing written
expect 2 "needs --pick FIRST,SECOND" "$bin" tessellate --library "$tmp/lib3-1.h5" --assign layers --pick 0
expect 2 "needs --pick FIRST,SECOND" "$bin" tessellate --library "$tmp/lib3-1.h5" --assign layers --pick 0,0,0
expect 2 "ends with a comma" "$bin" tessellate --library "$tmp/lib3-1.h5" --assign 0,0,0,0,0,0,0,0,
expect 2 "one packing per voxel, 8 here" "$bin" tessellate --library "$tmp/lib3-1.h5" --assign 0,0,0
expect 2 "not in the library of 1" "$bin" tessellate --library "$tmp/lib3-1.h5" --pick 3
expect 2 "cannot free 99 of 26" "$bin" tessellate --library "$tmp/lib3-1.h5" --free-exterior 99 --out "$tmp/no.h5"
[ ! -e "$tmp/no.h5" ] && ok || bad "a failed tessellate left a file"
expect 2 "t.h5: cannot write: the directory '.*missing' does not exist" "$bin" tessellate --library "$tmp/lib3-1.h5" --out "$tmp/missing/t.h5"
"$bin" jam --dim 3 --n 8 --pressure 1e-3 --protocol fast --seed 1 --out "$tmp/pbc.h5" > /dev/null && ok || bad "jam pbc"
expect 2 "voxel packings" "$bin" tessellate --library "$tmp/pbc.h5"
expect 2 "cannot open|No such file|does not exist" "$bin" tessellate --library "$tmp/missing.h5"
expect 2 "dimension|3D packings" "$bin" tessellate --library "$tmp/lib3-1.h5" --dim 2
"$bin" jam --dim 3 --n 6 --pressure 1e-3 --boundary fix --shape triclinic --protocol fast --seed 1 \
    --out "$tmp/tri.h5" > /dev/null && ok || bad "jam triclinic"
"$bin" jam --dim 2 --n 6 --pressure 1e-2 --boundary flex --protocol fast --minimizer newton --seed 1 \
    --out "$tmp/flex.h5" > /dev/null && ok || bad "jam flex"
# A FLEX voxel relaxed in its walls moved them almost affinely: re-seated in the parallelepiped
# nearest to them (within a tenth of the smallest radius), its homogeneous tessellation with the
# exterior held reproduces it there (C_difference at round-off), and moduli reads it back.
"$bin" tessellate --library "$tmp/flex.h5" --out "$tmp/tflex.h5" --json > "$tmp/tflex.json" \
    && ok || bad "tessellate a FLEX voxel"
json_check "$tmp/tflex.json" "j['voxel_fit'] > 0 and j['voxel_fit'] < 0.05 and j['relaxed'] and not j['unjammed'] and j['C_difference'] < 1e-9"
"$bin" moduli --in "$tmp/tflex.h5" --path tessellation --json > "$tmp/tflexm.json" && ok || bad "moduli of the FLEX tessellation"
# One wall vertex pushed 0.5 further: no parallelepiped is near, the voxel is refused.
$py - "$tmp/flex.h5" "$tmp/flexbad.h5" <<'PY' && ok || bad "distort a FLEX voxel"
import shutil, sys, h5py
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], 'r+') as f:
    v = f['packing/vertices']
    a = v[...]
    a.flat[0] += 0.5
    v[...] = a
PY
expect 2 "from the nearest parallelepiped, more than [0-9.]+, a tenth of the smallest radius" \
    "$bin" tessellate --library "$tmp/flexbad.h5"
expect 2 "another shape" "$bin" tessellate --library "$tmp/lib3-1.h5" --library "$tmp/tri.h5" --assign layers --pick 0,1

# --- examples/tessellation (built next to the CLI): homogeneous, layered and freed tessellations
ex="$(dirname "$bin")/../examples/tessellation"
if [ -x "$ex" ]; then
    "$ex" 2 8 1 3 2 2 2 > "$tmp/x2.csv" 2> "$tmp/x2.err" && ok || bad "example tessellation 2D"
    "$ex" 3 8 1 2 6 1 1 > "$tmp/x3.csv" 2> "$tmp/x3.err" && ok || bad "example tessellation 3D"
    if $py - "$tmp/x2.csv" 3 "$tmp/x3.csv" 2 <<'PY'
import sys, csv, math
for path, seeds in ((sys.argv[1], int(sys.argv[2])), (sys.argv[3], int(sys.argv[4]))):
    r = list(csv.DictReader(open(path)))
    kinds = [e['kind'] for e in r]
    free = 2 if path == sys.argv[1] else 1
    assert kinds.count('homogeneous') == seeds and kinds.count('layers') == seeds - 1, kinds
    assert kinds.count('free_exterior') == seeds * free, kinds
    for e in r:
        assert e['relaxed'] in '01' and e['unjammed'] in '01', e
        if e['kind'] != 'free_exterior':
            # interior vertex free only: relaxed and jammed; homogeneous: C of the voxel exactly
            # (docs/PHYSICS.md); layers: finite (the vertex moves, C leaves the voxel mean)
            assert e['relaxed'] == '1' and e['unjammed'] == '0', e
            if e['kind'] == 'homogeneous':
                assert float(e['C_difference']) < 1e-8, e
            assert math.isfinite(float(e['C_difference'])), e
            # A_G, A_C: NaN exactly where undefined (G_DC <= 0; a voxel held by its walls)
            assert all(float(e[k]) > 0 or math.isnan(float(e[k])) for k in ('A_G_tess', 'A_G_ref')), e
PY
    then ok; else bad "example tessellation output"; fi
    grep -q "0 not relaxed to 1e-14; homogeneous" "$tmp/x3.err" && ok || bad "example tessellation summary"
    expect 2 "need DIM" "$ex" 4
else
    bad "examples/tessellation not built next to $bin"
fi

echo "tessellation CLI: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
