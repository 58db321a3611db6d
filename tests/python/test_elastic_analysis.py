"""The elastic analysis from Python: directional moduli, wave speeds and Hill estimates against
pymatgen's ElasticTensor on every crystal of data/ (to 1e-10), and the analysis against the CLI on
the same input (bit for bit) and on bad input (same messages)."""
import gzip
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import equals_json, same_message

pymatgen = pytest.importorskip("pymatgen.analysis.elasticity")
from pymatgen.analysis.elasticity import ElasticTensor  # noqa: E402
from pymatgen.core import Lattice, Structure  # noqa: E402


def unit_pairs(rng, count):
    """count unit vectors n and unit m perpendicular to each."""
    n = rng.normal(size=(count, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    m = np.cross(n, rng.normal(size=(count, 3)))
    m /= np.linalg.norm(m, axis=1)[:, None]
    return n, m


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b))


def test_directional_moduli_equal_pymatgen_on_every_crystal(gv, crystals_path):
    db = gv.read_crystals(crystals_path)
    rng = np.random.default_rng(5)
    worst = {}
    for C in db["elastic_tensor"]:
        et = ElasticTensor.from_voigt(C)
        S = et.compliance_tensor  # the full tensor S_ijkl
        n, m = unit_pairs(rng, 3)
        got = gv.directional_moduli(C, n, m)
        modes = gv.wave_modes(C, n)
        for k in range(3):
            ref = {
                "E": 1 / S.einsum_sequence([n[k]] * 4),
                "M": et.directional_elastic_mod(n[k]),
                "nu": et.directional_poisson_ratio(n[k], m[k]),
                "G": 1 / (4 * S.einsum_sequence([n[k], m[k], n[k], m[k]])),
                "beta": np.einsum("ijkk,i,j", np.asarray(S), n[k], n[k]),
            }
            for name, value in ref.items():
                worst[name] = max(worst.get(name, 0), rel(got[name][k], value))
            # The Christoffel matrix is pymatgen's Green-Christoffel tensor.
            christoffel = np.linalg.eigvalsh(et.green_kristoffel(n[k]))[::-1]
            worst["modulus"] = max(worst.get("modulus", 0),
                                   np.max(np.abs(modes["modulus"][k] - christoffel))
                                   / np.max(np.abs(christoffel)))
    assert all(w < 1e-10 for w in worst.values()), worst


def test_hill_estimates_and_anisotropy_equal_pymatgen(gv, crystals_path):
    db = gv.read_crystals(crystals_path)
    C = db["elastic_tensor"]
    a = gv.anisotropy(C)
    worst = {}
    for k in range(len(C)):
        et = ElasticTensor.from_voigt(C[k])
        for name, value in [("K_V", et.k_voigt), ("G_V", et.g_voigt), ("K_R", et.k_reuss),
                            ("G_R", et.g_reuss), ("A_U", et.universal_anisotropy)]:
            worst[name] = max(worst.get(name, 0), abs(a[name][k] - value) / max(1.0, abs(value)))
    assert all(w < 1e-10 for w in worst.values()), worst
    # The Hill fields of the full analysis, on a sample of the database.
    for k in range(0, len(C), 97):
        et = ElasticTensor.from_voigt(C[k])
        r = gv.elastic_analysis(C[k])
        assert rel(r["K_Hill"], et.k_vrh) < 1e-10
        assert rel(r["G_Hill"], et.g_vrh) < 1e-10
        assert rel(r["E_Hill"], et.y_mod / 1e9) < 1e-10  # pymatgen: GPa -> Pa
        assert rel(r["nu_Hill"], et.homogeneous_poisson) < 1e-10


def test_isotropic_wave_speeds_equal_pymatgen(gv, crystals_path):
    """pymatgen's long_v, trans_v are the speeds of the isotropic solid with the Hill moduli: the
    Christoffel speeds of that solid's tensor, at the structure's mass density."""
    db = gv.read_crystals(crystals_path)
    structure = Structure(Lattice.cubic(3.1), ["Fe"], [[0, 0, 0]])
    rho = structure.density * 1e3  # g/cm^3 -> kg/m^3
    rho_pymatgen = 1.6605e3 * float(structure.composition.weight) / structure.volume
    for k in range(0, len(db["elastic_tensor"]), 131):
        et = ElasticTensor.from_voigt(db["elastic_tensor"][k])
        K, G = et.k_vrh, et.g_vrh
        lam = K - 2 * G / 3
        iso = np.zeros((6, 6))
        iso[:3, :3] = lam
        iso[range(3), range(3)] = lam + 2 * G
        iso[range(3, 6), range(3, 6)] = G
        modes = gv.wave_modes(iso * 1e9, np.array([0.3, -0.5, 0.8]), density=rho_pymatgen)
        assert rel(modes["speed"][0], et.long_v(structure)) < 1e-10
        assert rel(modes["speed"][2], et.trans_v(structure)) < 1e-10
        assert rel(rho, rho_pymatgen) < 1e-3  # the same density, to pymatgen's amu constant


def write_lines(path, stack):
    with open(path, "w") as f:
        for C in stack:
            f.write(" ".join(repr(float(v)) for v in np.asarray(C).ravel()) + "\n")


@pytest.mark.parametrize("dim", [2, 3])
def test_analysis_equals_cli(gv, cli, tmp_path, dim):
    C, _, _ = gv.random_elastic_tensors(dim, delta=0.2, count=3, seed=11)
    path = tmp_path / "lines.txt"
    write_lines(path, C)
    ref = cli.json("elastic-analysis", "--density", 2.5, path)
    got = gv.elastic_analysis(C, density=2.5)
    assert ref["dimension"] == dim and len(got) == 3
    for k, row in enumerate(ref["tensors"]):
        assert {n for n in row if n != "line"} == set(got[k]), "the same fields"
        for name, value in row.items():
            if name != "line":
                assert equals_json(got[k][name], value), (name, k)
    one = gv.elastic_analysis(C[1], density=2.5)
    assert one["E_max"] == got[1]["E_max"] and one["symmetry_class"] == got[1]["symmetry_class"]


def test_crystal_symmetry_equals_cli(gv, cli, tmp_path, crystals_path):
    """On a 12-crystal subset of the database: the same summary both ways, consistent with the
    class each tensor's own analysis finds."""
    with gzip.open(crystals_path, "rt") as f:
        table = json.load(f)
    table["data"] = table["data"][::100]
    table["index"] = table["index"][::100]
    subset = tmp_path / "subset.json"
    subset.write_text(json.dumps(table))
    ref = cli.json("elastic-analysis", "--crystals", subset)
    got = gv.crystal_symmetry(str(subset))
    for name in ["tensors", "recovered", "more_symmetric", "less_symmetric", "other",
                 "declared", "found", "misses"]:
        assert got[name] == ref[name], name
    assert np.array_equal(got["confusion"], np.array(ref["confusion"]))
    assert got["tensors"] == len(table["data"]) == got["confusion"].sum()
    assert got["recovered"] + got["more_symmetric"] + got["less_symmetric"] + got["other"] \
        == got["tensors"]
    db = gv.read_crystals(str(subset))
    for k in range(len(db["elastic_tensor"])):
        found = gv.elastic_analysis(db["elastic_tensor"][k])["symmetry_class"]
        row = got["declared"].index(db["crystal_system"][k])
        assert got["confusion"][row, got["found"].index(found)] >= 1


def test_bad_input_same_messages(gv, cli, tmp_path):
    C, _, _ = gv.random_elastic_tensors(3, delta=0.2, count=1, seed=1)
    path = tmp_path / "one.txt"
    write_lines(path, C)
    for option, value in [("density", 0.0), ("density", math.inf),
                          ("symmetry_tolerance", -1.0)]:
        with pytest.raises(ValueError) as e:
            gv.elastic_analysis(C[0], **{option: value})
        same_message(e.value, cli.fails("elastic-analysis",
                                        "--%s=%r" % (option.replace("_", "-"), value), path))
    singular = np.diag([1.0, 1, 1, 1, 1, 0])
    write_lines(path, [singular])
    with pytest.raises(ValueError) as e:
        gv.elastic_analysis(singular)
    assert cli.fails("elastic-analysis", path) == f"{path} line 1: {e.value}"
    with pytest.raises(ValueError) as e2:
        gv.elastic_analysis(np.stack([C[0], singular]))
    assert str(e2.value) == f"C[1]: {e.value}"
    with pytest.raises(ValueError, match="singular"):
        gv.directional_moduli(singular, np.array([1.0, 0, 0]))
    bad = C[0].copy()
    bad[2, 2] = math.nan
    for f in (gv.elastic_analysis, lambda c: gv.directional_moduli(c, np.ones(3)),
              lambda c: gv.wave_modes(c, np.ones(3))):
        with pytest.raises(ValueError, match="non-finite"):
            f(bad)
    with pytest.raises(ValueError, match="one tensor .* or a list"):
        gv.elastic_analysis(np.stack([C, C]))  # (2, 1, 6, 6): refused before any work
    with pytest.raises(ValueError, match="shape"):
        gv.directional_moduli(np.eye(6), np.ones(2))
    with pytest.raises(ValueError, match="perpendicular"):
        gv.directional_moduli(np.eye(6), np.array([1.0, 0, 0]), np.array([1.0, 1, 0]))


@pytest.mark.parametrize("dim", [2, 3])
def test_plot_tool_draws(tmp_path, dim):
    """tools/plot_elastic_analysis.py, small: a crystal beside a packing, one PNG."""
    from conftest import SOURCE
    out = tmp_path / f"ea{dim}.png"
    r = subprocess.run([sys.executable, os.path.join(SOURCE, "tools", "plot_elastic_analysis.py"),
                        str(out), "--dim", str(dim), "--n", "16", "--grid", "31",
                        "--crystals", os.path.join(SOURCE, "data", "crystals_2015.json.gz")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 10000


def test_symmetry_distances_tool(tmp_path):
    """tools/symmetry_distances.py, small: every packing of a short sweep (periodic, a FIX voxel, a
    2x2 tessellation of four voxels, the tessellation of one, the voxels' mean) is at least as
    far from isotropy as from square symmetry (square holds isotropic), both in (0, 1]; the
    tessellation of one voxel everywhere has that voxel's C, so its distances are the voxel's."""
    from conftest import SOURCE
    out = tmp_path / "d.json"
    r = subprocess.run([sys.executable, os.path.join(SOURCE, "tools", "symmetry_distances.py"),
                        "--dim", "2", "--ns", "16", "--seeds", "4", "--pressures", "3",
                        "--boundaries", "pbc,fix,tessellation", "--json", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = json.loads(out.read_text())["rows"]
    kinds = {"pbc", "fix", "tess_hetero", "tess_homog", "voxel_mean"}
    assert {row["boundary"] for row in rows} == kinds
    assert len([row for row in rows if row["boundary"] in ("pbc", "fix")]) == 24
    for row in rows:
        assert 0 < row["cubic"] <= row["isotropic"] + 1e-12 <= 1 + 1e-12, row
    # Seed 1's voxel against the homogeneous tessellation of it, pressure by pressure.
    voxel = [row for row in rows if row["boundary"] == "fix" and row["seed"] == 1]
    homog = [row for row in rows if row["boundary"] == "tess_homog"]
    assert len(homog) == 3
    for v, h in zip(voxel, homog):
        assert v["pN2"] == h["pN2"]
        assert abs(v["isotropic"] - h["isotropic"]) < 1e-8 * v["isotropic"], (v, h)
        assert abs(v["cubic"] - h["cubic"]) < 1e-8 * v["cubic"], (v, h)
