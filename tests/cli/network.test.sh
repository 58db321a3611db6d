#!/usr/bin/env bash
# CLI contract of the spring-network model (issue 30): a network written by any HDF5 writer to
# the schema of docs/FORMAT.md ("Spring networks"; here h5py, with its bonds found by numpy, a
# route independent of the library's) is read by `granvox moduli`, whose C matches the closed
# forms (docs/ELASTIC.md) by linear response and by finite strain; a floppy network is reported
# with its zero modes; bad networks, unknown models and commands that need a packing exit 2
# with a message; the crystal spring networks of `granvox crystal-networks` (Appendix D).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# write_network FILE LATTICE COPIES A K [K2] [EDIT]: cubic (NN k, NNN k2), fcc or triangular
write_network() {
    $py - "$@" <<'PY'
import sys, itertools, h5py, numpy as np
out, lattice, copies, a, k = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
k2 = float(sys.argv[6]) if len(sys.argv) > 6 else 0.0
edit = sys.argv[7] if len(sys.argv) > 7 else ''
if lattice == 'fcc':
    A, basis, shells = a * np.eye(3), np.array([[0, 0, 0], [.5, .5, 0], [.5, 0, .5], [0, .5, .5]]), [(a / 2 ** .5, k)]
elif lattice == 'triangular':
    A, basis, shells = np.array([[a, a / 2], [0, a * 3 ** .5 / 2]]), np.zeros((1, 2)), [(a, k)]
else:
    d = 3 if lattice == 'cubic3' else 2
    A, basis, shells = a * np.eye(d), np.zeros((1, d)), [(a, k)] + ([(a * 2 ** .5, k2)] if k2 > 0 else [])
D = A.shape[0]
cells = list(itertools.product(range(copies), repeat=D))
pos = np.array([A @ (np.array(c) + b) for c in cells for b in basis])
H = copies * A
bonds, images, rest, stiff = [], [], [], []
for i in range(len(pos)):
    for j in range(i, len(pos)):
        for n in itertools.product(range(-2, 3), repeat=D):
            if i == j:  # a node and its own image: n != 0, one of each pair +n, -n
                first = [v for v in n if v != 0][:1]
                if not first or first[0] < 0:
                    continue
            l = np.linalg.norm(pos[j] + H @ np.array(n) - pos[i])
            for dist, kk in shells:
                if abs(l - dist) < 1e-9 * dist:
                    bonds.append((i, j)); images.append(n); rest.append(l); stiff.append(kk)
if edit == 'bad_index':
    bonds[0] = (0, len(pos))
if edit == 'bad_stiffness':
    stiff[0] = -1.0
with h5py.File(out, 'w') as f:
    g = f.create_group('network')
    g.attrs['model'] = 'unknown_model' if edit == 'bad_model' else 'spring_network'
    g.attrs['dimension'] = D
    g['positions'] = pos
    g['cell'] = H
    g['bonds'] = np.array(bonds, dtype=np.int64).reshape(-1, 2)
    g['images'] = np.array(images, dtype=np.int64).reshape(-1, D)
    g['rest_length'] = np.array(rest)
    g['stiffness'] = np.array(stiff)
print(len(pos), len(bonds))
PY
}

# --- FCC (3D) and triangular (2D): C by linear response and by finite strain = closed forms
write_network "$tmp/fcc.h5" fcc 2 1.1 0.7 > "$tmp/fcc.counts" && ok || bad "write fcc"
[ "$(cat "$tmp/fcc.counts")" = "32 192" ] && ok || bad "fcc counts $(cat "$tmp/fcc.counts")"
"$bin" moduli --in "$tmp/fcc.h5" --json > "$tmp/fcc.json" && ok || bad "moduli fcc"
json_check "$tmp/fcc.json" "j['model']=='spring_network' and j['path']=='network' and j['boundary']=='pbc' and j['potential']=='springs' and j['ok'] and j['linear_response_ok'] and j['rattlers']==0 and j['zero_pivots']==0 and j['dimension']==3 and j['N']==32"
closed_fcc="[[2*0.7/1.1 if a==b else 0.7/1.1 for b in range(3)]+[0]*3 for a in range(3)]+[[0]*3+[0.7/1.1 if a==b else 0 for b in range(3)] for a in range(3)]"
json_check "$tmp/fcc.json" "max(abs(j['C_energy'][a][b]-($closed_fcc)[a][b]) for a in range(6) for b in range(6))<=1e-12 and max(abs(j['C_stress'][a][b]-($closed_fcc)[a][b]) for a in range(6) for b in range(6))<=1e-12"
"$bin" moduli --in "$tmp/fcc.h5" --method finite --scheme central --step 1e-6 --json > "$tmp/fcc_f.json" && ok || bad "moduli finite fcc"
json_check "$tmp/fcc_f.json" "j['finite_strain_ok'] and max(abs(j['C_stress'][a][b]-($closed_fcc)[a][b]) for a in range(6) for b in range(6))<=1e-6"

write_network "$tmp/tri.h5" triangular 4 0.9 0.8 > /dev/null && ok || bad "write triangular"
"$bin" moduli --in "$tmp/tri.h5" --json > "$tmp/tri.json" && ok || bad "moduli triangular"
json_check "$tmp/tri.json" "j['ok'] and j['dimension']==2 and abs(j['C_energy'][0][0]-3*3**.5/4*0.8)<=1e-12 and abs(j['C_energy'][0][1]-3**.5/4*0.8)<=1e-12 and abs(j['C_energy'][2][2]-3**.5/4*0.8)<=1e-12 and abs(j['A_G'])<=1e-12"

# --- the result stored back (--out) beside the network, which still reads
"$bin" moduli --in "$tmp/tri.h5" --out > /dev/null && ok || bad "moduli --out network"
$py -c "import h5py; f = h5py.File('$tmp/tri.h5'); assert 'network/moduli/linear' in f and f['network'].attrs['model'] == 'spring_network'" && ok || bad "stored moduli of a network"
"$bin" moduli --in "$tmp/tri.h5" --json > "$tmp/tri2.json" && ok || bad "network readable after --out"

# --- a floppy network: not ok, its zero modes counted (3 * 3^2 - 3 beyond the translations)
write_network "$tmp/floppy.h5" cubic3 3 1.0 1.0 > /dev/null && ok || bad "write floppy"
"$bin" moduli --in "$tmp/floppy.h5" --json > "$tmp/floppy.json" && ok || bad "moduli floppy"
json_check "$tmp/floppy.json" "not j['ok'] and not j['linear_response_ok'] and j['zero_pivots']==24 and any('zero' in f for f in j['flags'])"
write_network "$tmp/square.h5" cubic2 4 1.0 1.0 0.4 > /dev/null && ok || bad "write square"
"$bin" moduli --in "$tmp/square.h5" --json > "$tmp/square.json" && ok || bad "moduli square"
json_check "$tmp/square.json" "j['ok'] and abs(j['C_energy'][0][0]-1.4)<=1e-12 and abs(j['C_energy'][0][1]-0.4)<=1e-12 and abs(j['C_energy'][2][2]-0.4)<=1e-12"

# --- bad input: exit 2, a message naming the file and what is wrong
write_network "$tmp/bad1.h5" fcc 2 1.0 1.0 0 bad_index > /dev/null
expect 2 "bad1.h5.*bond 0 names a node outside 0 \.\. 31" "$bin" moduli --in "$tmp/bad1.h5"
write_network "$tmp/bad2.h5" fcc 2 1.0 1.0 0 bad_stiffness > /dev/null
expect 2 "bad2.h5.*stiffness.*non-positive" "$bin" moduli --in "$tmp/bad2.h5"
write_network "$tmp/bad3.h5" fcc 2 1.0 1.0 0 bad_model > /dev/null
expect 2 "bad3.h5.*model 'unknown_model'.*packing, spring_network" "$bin" moduli --in "$tmp/bad3.h5"
expect 2 "fcc.h5.*spring_network.*rearrangements needs a packing" "$bin" rearrangements --in "$tmp/fcc.h5"
expect 2 "fcc.h5.*dimension 3, but --dim 2" "$bin" moduli --in "$tmp/fcc.h5" --dim 2

# --- crystal spring networks (paper Appendix D): the data in data/, an fcc crystal (Ir, 12 bonds
# a site) against the fcc closed form C11 = 2k/a, C12 = C44 = k/a (k = 1, a = sqrt 2 in units of
# the bond length), the pressures reached, the DFT tensor beside it; bad options exit 2
cn="$src/data/crystal_networks_2015.json.gz"
"$bin" crystal-networks --structures "$cn" --dft "$src/data/crystals_2015.json.gz" --only mp-101 --pressures 0,1e-4 --json > "$tmp/ir.json" && ok || bad "crystal-networks Ir"
json_check "$tmp/ir.json" "len(j['networks'])==1 and j['networks'][0]['formula']=='Ir' and j['networks'][0]['nodes']==32 and j['networks'][0]['bonds']==192 and j['networks'][0]['verdict']=='rigid'"
closed_ir="[[2/2**.5 if a==b else 1/2**.5 for b in range(3)]+[0]*3 for a in range(3)]+[[0]*3+[1/2**.5 if a==b else 0 for b in range(3)] for a in range(3)]"
json_check "$tmp/ir.json" "max(abs(j['networks'][0]['at'][0]['C'][a][b]-($closed_ir)[a][b]) for a in range(6) for b in range(6))<=1e-12"
json_check "$tmp/ir.json" "abs(j['networks'][0]['at'][1]['pressure']/1e-4-1)<=1e-6 and j['networks'][0]['at'][1]['relaxed'] and 'A_G' in j['networks'][0]['dft'] and j['summary']['verdicts']=={'rigid': 1}"
"$bin" crystal-networks --structures "$cn" --dft '' --limit 4 --bonds intersection --stiffness equal --pressures 0 > "$tmp/cn4.txt" && ok || bad "crystal-networks text"
grep -q "^4 networks from .* (intersection bonds, equal stiffness, 2^3 cells)" "$tmp/cn4.txt" && ok || bad "crystal-networks text summary: $(head -1 "$tmp/cn4.txt")"
expect 2 "bonds must be union or intersection, got 'some'" "$bin" crystal-networks --structures "$cn" --bonds some
expect 2 "pressures must be finite and >= 0" "$bin" crystal-networks --structures "$cn" --pressures 0,-1e-3
expect 2 "pressures: 'x' is not a number" "$bin" crystal-networks --structures "$cn" --pressures 1e-3,x
expect 2 "copies must be 1 \.\.\. 8, got 0" "$bin" crystal-networks --structures "$cn" --copies 0
expect 2 "copies must be 1 \.\.\. 8, got 9" "$bin" crystal-networks --structures "$cn" --copies 9
expect 2 "only.*holds no crystal 'mp-0'" "$bin" crystal-networks --structures "$cn" --only mp-0
expect 2 "nothing.json.*cannot open" "$bin" crystal-networks --structures "$tmp/nothing.json"

echo "network: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
