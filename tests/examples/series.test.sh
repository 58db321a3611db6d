#!/usr/bin/env bash
# The numbered example series (examples/0*.cpp, docs/EXAMPLES.md), each run small in 2D and 3D
# and its numbers checked: against known answers, against an independent route the example
# computes, and across examples and the CLI where two compute the same thing.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/../cli/common.sh"
ex="$(dirname "$bin")/../examples"

# run NAME ARGS...: the example's output into $tmp/NAME.out (exit 0 expected)
run() {
    local name=$1; shift
    if [ ! -x "$ex/$name" ]; then bad "examples/$name not built next to $bin"; return 1; fi
    if "$ex/$name" "$@" > "$tmp/$name.out" 2> "$tmp/$name.err"; then ok
    else bad "$name $* exited $?: $(cat "$tmp/$name.err")"; return 1; fi
}
# check NAME PYTHON: assertions over v[D][quantity] (lines "<D>D <quantity> <value>") and the
# finite-strain table rows f[D] (lines "<D>D step <scheme> gamma <g> error <e> ...") (dicts of scheme, gamma, error, ...)
check() {
    if $py - "$tmp/$1.out" "$2" <<'PY'
import sys, math, re
v = {2: {}, 3: {}}
f = {2: [], 3: []}
for line in open(sys.argv[1]):
    m = re.match(r'^([23])D (.*\S)\s+(\S+)$', line.rstrip('\n'))
    if not m:
        continue
    d, rest = int(m.group(1)), m.group(2) + ' ' + m.group(3)
    if rest.startswith('step '):
        t = rest.split()
        f[d].append({'scheme': t[1], **{t[k]: float(t[k + 1]) for k in range(2, len(t) - 1, 2)}})
    else:
        v[d][m.group(2)] = float(m.group(3))
ns = {'v': v, 'f': f, 'math': math}
for cond in sys.argv[2].split(';'):
    cond = cond.strip()
    if not cond:
        continue
    for d in (2, 3):
        ns['D'], ns['x'] = d, v[d]
        try:
            good = eval(cond, ns)
        except KeyError as e:
            sys.exit(f'{d}D: no quantity {e} in the output')
        if not good:
            sys.exit(f'{d}D: {cond} fails; values: {v[d]}')
PY
    then ok; else bad "$1 output"; fi
}

# --- 00: the README's tour (output "<D>D cubic tensor: A_G ..." lines, its own format)
if run 00_tour; then
    $py - "$tmp/00_tour.out" <<'PY' && ok || bad "00_tour output"
import sys, re
out = open(sys.argv[1]).read()
for d in (2, 3):
    kv = lambda tag: dict(re.findall(r'(\w+) (\S+)', re.search(rf'^{d}D {tag}: (.*)$', out, re.M).group(1)))
    p, m = kv('packing'), kv('moduli')
    assert p['jammed'] == '1' and abs(float(p['p']) / 1e-2 - 1) < 1e-3, p
    assert float(p['max_force']) <= 1e-14 and int(p['contacts']) >= int(p['isostatic']), p
    assert m['lr_ok'] == '1' and float(m['C11']) > 0 and float(m['A_G']) > 0, m
PY
    # the cubic tensor's A_G through the CLI, another front end of the same library
    printf '2.3 1.1 1.1 0 0 0 1.1 2.3 1.1 0 0 0 1.1 1.1 2.3 0 0 0 0 0 0 0.4 0 0 0 0 0 0 0.4 0 0 0 0 0 0 0.4\n' \
        | "$bin" anisotropy --convention paper --json - > "$tmp/cubic.json" && ok || bad "anisotropy"
    ag=$(sed -n 's/^3D cubic tensor: A_G \([^ ]*\).*/\1/p' "$tmp/00_tour.out")
    json_check "$tmp/cubic.json" "abs(j['tensors'][0]['A_G'] - $ag) < 1e-6"
fi

# --- 01: conventions, isotropy, rotations, closed forms against quadrature, crystals
if run 01_anisotropy "$src/data/crystals_2015.json.gz" 200; then
    check 01_anisotropy "
        abs(x['cubic A_G engineering/paper'] - 1) < 1e-12;
        abs(x['cubic G_DC paper/engineering'] - 4) < 1e-12;
        abs(x['cubic A_C paper/engineering'] - 0.5) < 1e-12;
        abs(x['isotropic A_G']) < 1e-12 and abs(x['isotropic A_C']) < 1e-12;
        abs(x['isotropic G_DC / mu (engineering)'] - 1) < 1e-12;
        x['triclinic: rotated vs original'] < 1e-12;
        x['closed form vs quadrature (max)'] < 1e-9;
        x['cubic A_G'] == v[2]['cubic A_G'] if D == 2 else abs(x['cubic A_G'] - 0.1091089451) < 1e-9;
        D == 2 or abs(x['Fe (mp-13) A^U'] / x['Fe (mp-13) A^U database'] - 1) < 1e-6;
        D == 2 or abs(x['W (mp-91) A^U'] / x['W (mp-91) A^U database'] - 1) < 1e-6;
        x['unstable: smallest eigenvalue'] < 0 and x['unstable: G_DC'] < 0 and x['unstable: A_G'] != x['unstable: A_G'] and x['unstable: A_G defined'] == 0;
        (x['W (mp-91) A_G'] if D == 3 else x['W (mp-91) xy plane A_G']) < 0.05;
        (x['Fe (mp-13) A_G'] if D == 3 else x['Fe (mp-13) xy plane A_G']) > 0.1"
    ag0=$(sed -n 's/^2D cubic tensor: A_G \([^ ]*\).*/\1/p' "$tmp/00_tour.out")
    ag1=$(sed -n 's/^2D cubic A_G  *\([0-9.e+-]*\)$/\1/p' "$tmp/01_anisotropy.out")
    $py -c "import sys; sys.exit(0 if abs($ag0 - $ag1) < 1e-6 else 1)" && ok || bad "00 and 01 differ on the cubic tensor: $ag0 $ag1"
    expect 2 "crystals|cannot open" "$ex/01_anisotropy" "$tmp/missing.json.gz"
fi

# --- 02: jamming, force balance, contacts, files; then `granvox moduli` reads the files
mkdir -p "$tmp/p"
if run 02_periodic_packing "$tmp/p" 32 1e-2 3; then
    check 02_periodic_packing "
        abs(x['pressure / target'] - 1) < 1e-3;
        x['max force'] <= 1e-14;
        x['excess contacts'] >= 0 and x['contacts'] == x['isostatic contacts'] + x['excess contacts'];
        x['read back identical'] == 1;
        0.5 < x['packing fraction'] < 0.95;
        abs(x['pressure'] - 1e-2) < 1e-5;
        x['enthalpy minimisations'] == 2 and abs(x['enthalpy pressure / target'] - 1) < 1e-8;
        x['enthalpy max force'] <= 1e-14;
        abs(x['enthalpy packing fraction'] - x['packing fraction']) < 0.05"
    for d in 2 3; do
        [ -s "$tmp/p/packing_${d}d.xyz" ] && ok || bad "no packing_${d}d.xyz"
        "$bin" moduli --in "$tmp/p/packing_${d}d.h5" --json > "$tmp/m$d.json" && ok || bad "moduli of 02's ${d}D file"
    done
    expect 2 "PRESSURE" "$ex/02_periodic_packing" "$tmp/p" 31
fi

# --- 03: linear response against finite strain; the definitions; the CLI's C is the same
if run 03_elastic_tensor "$tmp/p"; then
    check 03_elastic_tensor "
        x['max force'] <= 1e-14 and x['linear response ok'] == 1;
        x['C with them: difference'] == 0 and x['smallest Hessian eigenvalue'] > 0;
        x['C^S - C^E vs prediction'] < 1e-9;
        x['C^S asymmetry'] < 5e-2;
        all(r['ok'] == 1 for r in f[D]) and len(f[D]) == 8;
        [r['error'] for r in f[D] if r['scheme'] == 'forward' and r['gamma'] == 1e-7][0] < 1e-4;
        [r['error'] for r in f[D] if r['scheme'] == 'central' and r['gamma'] == 1e-5][0] < 1e-5;
        [r['error'] for r in f[D] if r['scheme'] == 'forward' and r['gamma'] == 1e-9][0] < 1e-3"
    for d in 2 3; do
        c11=$(sed -n "s/^${d}D C^S_11  *\(.*\)$/\1/p" "$tmp/03_elastic_tensor.out")
        json_check "$tmp/m$d.json" "abs(j['C_stress'][0][0] / $c11 - 1) < 1e-9"
    done
    expect 2 "no such file" "$ex/03_elastic_tensor" "$tmp/nowhere"
fi

# --- 04: a new potential and a new minimiser, each checked against an independent route
if run 04_custom_policies 16 1e-2 2; then
    check 04_custom_policies "
        x['potential d1 vs differences'] < 1e-5 and x['potential d2 vs differences'] < 1e-5;
        abs(x['potential d2(0) * 72 eps'] - 1) < 1e-12;
        x['scene gradient vs differences'] < 1e-5 and x['scene Hessian vs differences'] < 1e-5;
        x['quadratic converged'] == 1 and x['quadratic |x - c|'] < 1e-12;
        abs(x['jammed: pressure / target'] - 1) < 1e-3 and x['jammed: max force'] <= 1e-14;
        x['linear response ok'] == 1 and x['finite strain ok'] == 1;
        x['C^S finite vs linear'] < 1e-5 and x['C^E finite vs linear'] < 1e-5"
fi

# --- 05: FIX and FLEX voxels
if run 05_walls 8 1e-2 2; then
    check 05_walls "
        abs(x['FIX pressure / target'] - 1) < 1e-3 and x['FIX max force'] <= 1e-14;
        x['FIX wall contacts'] > 0 and x['FIX contacts'] >= x['FIX isostatic contacts'];
        x['FIX state size / (D N)'] == 1 and x['FIX linear response ok'] == 1;
        x['FIX C^S finite vs linear'] < 1e-6;
        x['FLEX vertices in the state'] == 2 ** D;
        abs(x['FLEX pressure / target'] - 1) < 1e-3 and x['FLEX max force'] <= 1e-14;
        x['FLEX vertex distance from fit'] < 0.05 and x['FLEX linear response ok'] == 1;
        0.8 < x['FLEX volume / FIX volume'] < 1.2;
        all(math.isfinite(x[k]) for k in ('FIX A_G', 'FLEX A_G', 'PBC A_G'))"
fi

# --- 06: tessellations reproduce their voxels (homogeneous) and the voxel mean (layers)
if run 06_tessellation 6 10 2; then
    check 06_tessellation "
        x['library packings'] == 2 and x['free vertices'] >= 1;
        x['grains in the tessellation'] == 6 * 2 ** D;
        x['max force after relaxation'] <= 1e-14;
        x['homogeneous |C_tess - C_vox|/|C_vox|'] < 1e-9;
        x['layered relaxed'] == 1;
        x['layered unjammed'] == 1 or x['layered |C_tess - C_mean|/|C_mean|'] < 0.2"
fi

# --- 07: spring networks against their closed forms; the floppy one reports its zero modes
if run 07_spring_network 3 0.5; then
    check 07_spring_network "
        x['ok'] == 1 and x['closed_form_error'] < 1e-12;
        x['nodes'] == 3 ** D and x['bonds'] == (9 if D == 3 else 4) * 3 ** D;
        abs(x['C11'] - (2.0 if D == 3 else 1.5)) < 1e-12 and abs(x['C12'] - 0.5) < 1e-12;
        abs(x['C_shear'] - 0.5) < 1e-12;
        x['floppy_ok'] == 0 and x['floppy_zero_modes'] == x['floppy_expected_zero_modes'] > 0"
fi

# --- 08: every format of other codes gives the packing back (the same energy and pressure); a
# file of LAMMPS's habits comes in where LAMMPS would have it; LAMMPS runs the example's files
mkdir -p "$tmp/o"
if run 08_other_codes "$tmp/o" 32 1e-2 2; then
    check 08_other_codes "
        all(x[f + ' identical'] == 1 and x[f + ' energy difference'] == 0 and x[f + ' pressure difference'] == 0 for f in ('lammps-data', 'lammps-dump', 'gsd', 'extxyz'));
        abs(x['pressure'] - 1e-2) < 1e-4;
        x['LAMMPS habits: grains'] == 2 and x['LAMMPS habits: largest offset'] < 1e-13;
        x['LAMMPS habits: protocol is imported'] == 1"
    if command -v lmp > /dev/null; then
        for d in 2 3; do
            e=$(sed -n "s/^${d}D energy  *\(.*\)$/\1/p" "$tmp/08_other_codes.out")
            le=$(cd "$tmp/o" && lmp -in "packing_${d}d.in" -log none -nocite 2>&1 | sed -n 's/^granvox energy \(\S*\) pressure.*/\1/p')
            $py -c "import sys; sys.exit(0 if abs($le / $e - 1) < 1e-9 else 1)" && ok || bad "LAMMPS energy $le of 08's ${d}D files, not $e (10 digits)"
        done
    else
        bad "lmp (Debian's lammps) is not installed: scripts/setup.sh installs it"
    fi
    expect 2 "usage: 08_other_codes DIR" "$ex/08_other_codes"
fi

# --- 09: directional moduli, wave speeds and symmetry classes of a packing and of iron, each
# against its independent route (a dense sample, a rotated compliance, a closed form); C fitted
# back from noisy wave moduli (to about the noise) and from exact Young's and shear moduli
if run 09_lab_moduli "$src/data/crystals_2015.json.gz" 32; then
    check 09_lab_moduli "
        abs(x['isotropic v_P / closed form'] - 1) < 1e-12;
        x['packing jammed'] == 1 and 0.5 < x['packing p N^2'] < 2;
        all(-1e-12 <= x[c + ' q_min sample - found (>= 0)'] < 1e-3 and -1e-12 <= x[c + ' found - q_max sample (>= 0)'] < 1e-3 and x[c + ' q vs rotated compliance'] < 1e-12 for c in ('packing', 'Fe' if D == 3 else 'Fe xy plane'));
        x['packing distance isotropic'] > 1e-3;
        x['packing positive definite'] == 1 or (x['packing E_min'] == -math.inf and x['packing E_max'] == math.inf and x['packing waves propagate'] == 0) or x['packing E_max'] > x['packing E_min'];
        x['Fe waves propagate' if D == 3 else 'Fe xy plane waves propagate'] == 1;
        (x['Fe distance cubic'] if D == 3 else x['Fe xy plane distance square']) < 1e-2;
        (x['Fe distance isotropic'] if D == 3 else x['Fe xy plane distance isotropic']) > 1e-2;
        x['Fe positive definite' if D == 3 else 'Fe xy plane positive definite'] == 1;
        all(x[c + ' wave fit determined'] == 1 and 1e-3 < x[c + ' wave fit rms residual'] < 0.02 and x[c + ' wave fit |C - C_true| / |C_true|'] < 0.05 and x[c + ' E,G fit determined'] == 1 and x[c + ' E,G fit |C - C_true| / |C_true|'] < 1e-10 for c in ('packing', 'Fe' if D == 3 else 'Fe xy plane'));
        x['Fe wave fit A_G relative error' if D == 3 else 'Fe xy plane wave fit A_G relative error'] < 0.1"
    expect 2 "N must be" "$ex/09_lab_moduli" "$src/data/crystals_2015.json.gz" 3
fi

# --- 10: a network brought to a pressure by the enthalpy route; the crystal network of Ir (fcc)
# against the fcc closed form, at p = 0 and under pressure, beside its DFT tensor
if run 10_crystal_networks "$src/data/crystal_networks_2015.json.gz" mp-101 1e-3; then
    check 10_crystal_networks "
        x['converged'] == 1 and abs(x['pressure'] / 1e-3 - 1) < 1e-6 and x['volume_strain'] < 0;
        abs(x['C11_after'] / x['C11_before'] - 1) < 0.05;
        D == 2 or (x['crystal mp-101 Ir'] == 1 and x['crystal nodes'] == 32 and x['crystal bonds'] == 192 and x['crystal rigid'] == 1);
        D == 2 or (x['crystal fcc_closed_form_error'] < 1e-12 and x['crystal p0 pressure'] == 0 and abs(x['crystal p pressure'] / 1e-3 - 1) < 1e-6);
        D == 2 or (abs(x['crystal p0 A_G'] - x['crystal p0 affine A_G']) < 1e-12 and abs(x['crystal p A_G'] - x['crystal p0 A_G']) < 1e-2);
        D == 2 or (0 < x['dft A_G'] < 1 and 0 < x['dft A_C'] < 1)"
    expect 2 "holds no crystal mp-0" "$ex/10_crystal_networks" "$src/data/crystal_networks_2015.json.gz" mp-0
    expect 2 "PRESSURE must be > 0" "$ex/10_crystal_networks" "$src/data/crystal_networks_2015.json.gz" mp-101 0
fi

echo "series: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
