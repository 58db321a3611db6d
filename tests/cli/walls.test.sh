#!/usr/bin/env bash
# CLI contract of issue 10: granvox jam/sweep/moduli with --boundary fix|flex, the HDF5 and XYZ
# output of walled packings, granvox voxel-modes, and exit code 2 with a message for bad input.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

expect 0 "usage: granvox voxel-modes" "$bin" voxel-modes --help

# --- voxel-modes: 6 rigid + 1 shear zero modes of 24 in 3D (every plane), 3 + 1 of 8 in 2D
for plane in xy xz yz; do
    "$bin" voxel-modes --dim 3 --plane $plane --json > "$tmp/m3$plane.json" && ok || bad "voxel-modes $plane"
    json_check "$tmp/m3$plane.json" "j['dof']==24 and j['zero_modes']==7 and j['rigid_modes']==6 and j['shear_modes']==1 and j['shear_overlap']>0.999 and len(j['eigenvalues'])==24 and min(j['eigenvalues'])>-1e-9"
done
"$bin" voxel-modes --dim 2 --json > "$tmp/m2.json" && ok || bad "voxel-modes 2D"
json_check "$tmp/m2.json" "j['dof']==8 and j['zero_modes']==4 and j['rigid_modes']==3 and j['shear_modes']==1"
"$bin" voxel-modes --dim 3 --shape triclinic --json > "$tmp/mt.json" && ok || bad "voxel-modes triclinic"
json_check "$tmp/mt.json" "j['zero_modes']==7 and j['rigid_modes']==6"

# --- jam in voxels: FIX triclinic (3D), FLEX (2D), FIX square (2D) with XYZ
"$bin" jam --dim 3 --n 12 --pressure 1e-3 --boundary fix --shape triclinic --protocol fast --seed 2 \
    --out "$tmp/f3.h5" --xyz "$tmp/f3.xyz" --json > "$tmp/f3.json" && ok || bad "jam fix 3D"
json_check "$tmp/f3.json" "j['boundary']=='fix' and abs(j['pressure']-1e-3)/1e-3<1e-3 and j['max_force']<=1e-14 and j['contacts']>=j['isostatic_contacts']"
"$bin" jam --dim 2 --n 12 --pressure 1e-3 --boundary flex --protocol fast --seed 4 \
    --out "$tmp/x2.h5" --json > "$tmp/x2.json" && ok || bad "jam flex 2D"
json_check "$tmp/x2.json" "j['boundary']=='flex' and abs(j['pressure']-1e-3)/1e-3<1e-3"
"$bin" jam --dim 3 --n 6 --pressure 1e-3 --boundary flex --flex-plane yz --protocol fast --seed 4 \
    --out "$tmp/x3.h5" > /dev/null && ok || bad "jam flex 3D"
# the paper's protocol (growth by dphi/phi = 1e-3 from phi = 0.005) inside both kinds of walls
for b in fix flex; do
    "$bin" jam --dim 2 --n 6 --pressure 1e-3 --boundary $b --protocol paper --out "$tmp/pp$b.h5" --json > "$tmp/pp$b.json" && ok || bad "jam paper $b"
    json_check "$tmp/pp$b.json" "j['protocol']=='paper' and j['boundary']=='$b' and abs(j['pressure']-1e-3)/1e-3<1e-3 and j['minimisations']>1000"
done
head -1 "$tmp/f3.xyz" | grep -qx 20 && ok || bad "xyz: 12 grains + 8 vertices"
grep -q 'pbc="F F F"' "$tmp/f3.xyz" && ok || bad "xyz: no periodicity for walls"
[ "$(grep -c '^V ' "$tmp/f3.xyz")" = 8 ] && ok || bad "xyz: 8 vertex particles"
if $py - "$tmp/f3.h5" "$tmp/x2.h5" "$tmp/x3.h5" <<'PY'
import sys, h5py, numpy as np
txt = lambda v: v.decode() if isinstance(v, bytes) else v
f, x2, x3 = (h5py.File(p, 'r')['packing'] for p in sys.argv[1:4])
assert txt(f.attrs['boundary']) == 'fix' and txt(f.attrs['shape']) == 'triclinic'
assert txt(f.attrs['wall_form']) == 'per_triangle'
assert f['vertices'].shape == (8, 3) and list(f['free_vertices'][()]) == [0] * 8
c = f['cell'][()]   # columns: the voxel's edge vectors at rest, triclinic angles
ang = lambda a, b: np.degrees(np.arccos(c[:, a] @ c[:, b] / np.linalg.norm(c[:, a]) / np.linalg.norm(c[:, b])))
assert abs(ang(0, 1) - 75) < 1e-9 and abs(ang(0, 2) - 60) < 1e-9 and abs(ang(1, 2) - 45) < 1e-9
# FIX: the vertices are the corners of the cell
corners = np.array([[(k >> a) & 1 for a in range(3)] for k in range(8)], float) @ c.T
assert np.allclose(f['vertices'][()], corners, atol=1e-12)
assert txt(x2.attrs['boundary']) == 'flex' and x2['vertices'].shape == (4, 2)
assert list(x2['free_vertices'][()]) == [0] * 4       # relaxed to the target, then held
assert txt(x3.attrs['flex_plane']) == 'yz'
m = f['mesh']
assert m['facets'].shape == (12, 3) and m['edges'].shape == (18, 2) and m['hinges'].shape == (6, 4)
assert sorted(set(m['facet_face'][()])) == list(range(6)) and list(m['springs'][()]) == [0] * 18
assert list(x3['mesh/springs'][()]).count(1) == 16 and x2['mesh/facets'].shape == (4, 2)
PY
then ok; else bad "HDF5 content of walled packings"; fi

# --- moduli of walled packings: linear response equals finite strain (central, 1e-6)
for f in f3 x2 x3; do
    "$bin" moduli --in "$tmp/$f.h5" --json > "$tmp/$f.lr.json" && ok || bad "moduli linear $f"
    "$bin" moduli --in "$tmp/$f.h5" --method finite --scheme central --step 1e-6 --json > "$tmp/$f.fs.json" && ok || bad "moduli finite $f"
    if $py - "$tmp/$f.lr.json" "$tmp/$f.fs.json" <<'PY'
import sys, json, numpy as np
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a['ok'] and b['ok'] and a['boundary'] in ('fix', 'flex')
for key in ('C_stress', 'C_energy'):
    ca, cb = np.array(a[key]), np.array(b[key])
    assert np.linalg.norm(ca - cb) < 1e-6 * np.linalg.norm(ca), (key, np.linalg.norm(ca - cb) / np.linalg.norm(ca))
PY
    then ok; else bad "linear response against finite strain for $f"; fi
done

# --- sweep in a fixed voxel
"$bin" sweep --dim 2 --n 12 --boundary fix --pressures 3 --pmin 1e-4 --pmax 1e-2 --protocol fast \
    --out "$tmp/sw.h5" --json > "$tmp/sw.json" && ok || bad "sweep fix"
json_check "$tmp/sw.json" "j['boundary']=='fix' and len(j['sweep'])==3 and all(e['ok'] for e in j['sweep'])"

# --- examples/voxel_ensemble (built next to the CLI): a small ensemble, every line checked
ens="$(dirname "$bin")/../examples/voxel_ensemble"
if [ -x "$ens" ]; then
    "$ens" 2 fix-cubic 6,8 2 3 1e-4 1e-2 > "$tmp/e2.csv" && ok || bad "voxel_ensemble 2D"
    "$ens" 2 flex-cubic 8 1 2 1e-4 1e-3 > "$tmp/e3.csv" && ok || bad "voxel_ensemble 2D flex"
    "$ens" 3 fix-triclinic 8 1 2 1e-4 1e-3 > "$tmp/e3t.csv" && ok || bad "voxel_ensemble 3D triclinic"
    if $py - "$tmp/e2.csv" "$tmp/e3.csv" "$tmp/e3t.csv" <<'PY'
import sys, csv, math
counts = {sys.argv[1]: 12, sys.argv[2]: 2, sys.argv[3]: 2}
for path, rows in counts.items():
    r = list(csv.DictReader(open(path)))
    assert len(r) == rows, (path, len(r))
    for e in r:
        p, pt = float(e['p']), float(e['p_target'])
        assert abs(p - pt) / pt < 1e-3, e
        assert e['lr_ok'] == '1' and int(e['wall_contacts']) > 0 and int(e['excess']) >= 0, e
        assert all(math.isfinite(float(e[k])) for k in ('G_DC', 'B_DC')), e
        # A_G: defined where G_DC > 0 (a voxel held by its walls may have G_DC < 0), NaN elsewhere
        assert math.isnan(float(e['A_G'])) == (float(e['G_DC']) <= 0), e
        assert float(e['pN2']) == float(e['p']) * int(e['N']) ** 2 or abs(float(e['pN2']) / (p * int(e['N']) ** 2) - 1) < 1e-5
PY
    then ok; else bad "voxel_ensemble output"; fi
    expect 2 "KIND" "$ens" 3 box-cubic 8 1
else
    bad "examples/voxel_ensemble not built next to $bin"
fi

# --- bad input: exit 2 with a message; nothing written
expect 2 "boundary" "$bin" jam --dim 3 --n 12 --pressure 1e-3 --boundary wall --out "$tmp/b.h5"
expect 2 "angles" "$bin" jam --dim 3 --n 12 --pressure 1e-3 --boundary fix --angles 90,10,120 --out "$tmp/b.h5"
expect 2 "3 values" "$bin" jam --dim 3 --n 12 --pressure 1e-3 --boundary fix --angles 90 --out "$tmp/b.h5"
expect 2 "not a number" "$bin" jam --dim 3 --n 12 --pressure 1e-3 --boundary fix --angles 90,x,90 --out "$tmp/b.h5"
expect 2 "between 0 and 180" "$bin" jam --dim 2 --n 12 --pressure 1e-3 --boundary fix --angles 180 --out "$tmp/b.h5"
expect 2 "3D only" "$bin" jam --dim 2 --n 12 --pressure 1e-3 --boundary fix --shape triclinic --out "$tmp/b.h5"
expect 2 "voxels" "$bin" jam --dim 3 --n 12 --pressure 1e-3 --shape triclinic --out "$tmp/b.h5"
expect 2 "plane" "$bin" jam --dim 3 --n 12 --pressure 1e-3 --boundary flex --flex-plane zz --out "$tmp/b.h5"
expect 2 "harmonic" "$bin" jam --dim 3 --n 12 --pressure 1e-3 --boundary fix --potential hertzian --out "$tmp/b.h5"
[ ! -e "$tmp/b.h5" ] && ok || bad "a refused jam wrote its output"
# packing files that do not fit: another boundary kind, vertices missing, a NaN coordinate
for c in kind novert nan mesh; do cp "$tmp/f3.h5" "$tmp/$c.h5"; done
$py - "$tmp/kind.h5" "$tmp/novert.h5" "$tmp/nan.h5" "$tmp/mesh.h5" <<'PY'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], 'r+') as f: f['packing'].attrs['boundary'] = 'tessellation'
with h5py.File(sys.argv[2], 'r+') as f: del f['packing/vertices']
with h5py.File(sys.argv[3], 'r+') as f:
    p = f['packing/positions'][()]; p[3, 1] = np.nan; f['packing/positions'][...] = p
with h5py.File(sys.argv[4], 'r+') as f:
    e = f['packing/mesh/edges'][()]; e[0] = e[0][::-1]; f['packing/mesh/edges'][...] = e
PY
expect 2 "mesh" "$bin" moduli --in "$tmp/mesh.h5"
expect 2 "boundary 'tessellation'" "$bin" moduli --in "$tmp/kind.h5"
expect 2 "vertices" "$bin" moduli --in "$tmp/novert.h5"
expect 2 "non-finite" "$bin" moduli --in "$tmp/nan.h5"
expect 2 "dim" "$bin" voxel-modes --dim 4

echo "walls CLI: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
