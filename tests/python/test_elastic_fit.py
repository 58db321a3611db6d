"""The elastic tensor fitted to measurements from Python: the same fields as `granvox elastic-fit`
on the same data (wave moduli, speeds at a density, Young's and shear moduli), exact data of a
crystal and of a packing given back, a crystal whose wave moduli two tensors fit flagged, and the
same messages for bad data."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import SOURCE, equals_json


def half_sphere(k):
    """k directions of the upper half of a Fibonacci spiral (as the inverse tool draws them)."""
    sys.path.insert(0, os.path.join(SOURCE, "tools"))
    import inverse_wave_speeds as inv
    return inv.directions(3, k)


def same_fields(got, ref):
    assert set(got) == {k for k in ref if k not in ("command", "file")}
    for name, value in got.items():
        assert equals_json(value, ref[name]), name


@pytest.fixture(scope="module")
def packing_tensor(gv):
    C = gv.jam(dim=3, n=16, pressure=1 / 16 ** 2, seed=2).moduli()["C_stress"]
    return (C + C.T) / 2


def test_wave_fit_equals_cli(gv, cli, tmp_path, packing_tensor):
    n = half_sphere(12)
    modes = gv.wave_modes(packing_tensor, n, density=2.0)
    moduli = modes["modulus"].copy()
    moduli[3, 2] = math.nan  # one S2 wave not measured
    nulls = lambda row: [None if math.isnan(v) else v for v in row]  # noqa: E731
    # (a speed is NaN where the wave modulus is <= 0: not measured either)
    doc = {"density": 2.0,
           "waves": [{"n": list(n[k]), "moduli": nulls(moduli[k])} for k in range(6)]
           + [{"n": list(n[k]), "speeds": nulls(modes["speed"][k])} for k in range(6, 12)]}
    path = tmp_path / "waves.json"
    path.write_text(json.dumps(doc))
    ref = cli.json("elastic-fit", "--starts", 6, path)
    speeds_as_moduli = 2.0 * modes["speed"][6:] ** 2
    got = gv.fit_wave_moduli(n, np.concatenate([moduli[:6], speeds_as_moduli]), starts=6)
    same_fields(got, ref)
    measured = np.concatenate([moduli[:6], speeds_as_moduli])
    assert ref["kind"] == "waves" and ref["determined"]
    assert ref["measured"] == np.isfinite(measured).sum() >= 21
    assert np.linalg.norm(got["C"] - packing_tensor) < 1e-8 * np.linalg.norm(packing_tensor)
    # Python's speeds route turns speeds into moduli as the CLI's reader does.
    both = gv.fit_wave_moduli(n[6:], speeds=modes["speed"][6:], density=2.0, starts=6)
    assert np.array_equal(both["C"], gv.fit_wave_moduli(n[6:], speeds_as_moduli, starts=6)["C"])


def test_moduli_fit_equals_cli(gv, cli, tmp_path, crystals_path):
    C = gv.read_crystals(crystals_path)["elastic_tensor"][7]
    C = (C + C.T) / 2
    n = half_sphere(8)
    m = np.cross(n, [0.3, -0.5, 0.8])
    m /= np.linalg.norm(m, axis=1)[:, None]
    m2 = np.cross(n, m)
    E = gv.directional_moduli(C, n)["E"]
    shear_n, shear_m = np.concatenate([n, n]), np.concatenate([m, m2])
    G = gv.directional_moduli(C, shear_n, shear_m)["G"]
    doc = {"young": [{"n": list(n[k]), "value": E[k]} for k in range(8)],
           "shear": [{"n": list(shear_n[k]), "m": list(shear_m[k]), "value": G[k]}
                     for k in range(16)]}
    path = tmp_path / "moduli.json"
    path.write_text(json.dumps(doc))
    ref = cli.json("elastic-fit", path)
    got = gv.fit_engineering_moduli(n, E, shear_n, shear_m, G)
    same_fields(got, ref)
    assert ref["kind"] == "moduli" and ref["measured"] == 24 and ref["determined"]
    assert np.linalg.norm(got["C"] - C) < 1e-10 * np.linalg.norm(C)
    a = gv.anisotropy(C)
    assert abs(got["A_G"] / a["A_G"] - 1) < 1e-9 and abs(got["A_C"] / a["A_C"] - 1) < 1e-9


def test_two_tensors_that_fit_are_flagged(gv, crystals_path):
    """mp-11280's wave moduli along 15 directions are fitted to round-off by its own tensor and by
    one 21 % away from it (docs/ANISOTROPY.md): the fit keeps the linear start's, mp-11280's, and
    reports the other."""
    db = gv.read_crystals(crystals_path)
    C = db["elastic_tensor"][db["material_id"].index("mp-11280")]
    C = (C + C.T) / 2
    n = half_sphere(15)
    f = gv.fit_wave_moduli(n, gv.wave_modes(C, n)["modulus"])
    assert f["rms_residual"] < 1e-12 and f["determined"] and f["best_start"] == 0
    assert np.linalg.norm(f["C"] - C) < 1e-10 * np.linalg.norm(C)
    assert f["alternatives"] >= 1 and f["alternative_difference"] > 0.1


def test_bad_data_same_messages(gv, cli, tmp_path):
    n = half_sphere(8)
    moduli = np.ones((8, 3))
    cases = [
        ({"waves": [{"n": [0, 0], "moduli": [1, 1]}, {"n": [1, 0, 0], "moduli": [1, 1, 1]}]},
         "waves[1].n: must have 2 entries (dimension 2), got 3"),
        ({"waves": [{"n": [0, 0, 1]}]}, 'waves[0]: needs "n" and one of "moduli" or "speeds"'),
        ({"waves": [{"n": [0, 0, 1], "moduli": [1, 1, 1]}], "young": []},
         "document: gives waves and Young's or shear moduli: fit one kind"),
        ({"waves": [{"n": [0, 0, 1], "speeds": [1, -1, 1]}]},
         "waves[0].speeds: a wave speed must be >= 0 and finite, got -1"),
        ({"wave": []}, "wave: is not a field (dimension, density, waves, young, shear)"),
        ({"density": 0, "waves": []}, "density: must be a positive finite number"),
    ]
    for doc, message in cases:
        path = tmp_path / "bad.json"
        path.write_text(json.dumps(doc))
        assert cli.fails("elastic-fit", path) == f"{path}: {message}"
    path.write_text('{"waves": [], "waves": []}')
    assert "'waves' is given twice" in cli.fails("elastic-fit", path)
    # Bad data the library refuses: the same message both ways.
    doc = {"waves": [{"n": [0, 0, 0], "moduli": [1, 1, 1]}]}
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError) as e:
        gv.fit_wave_moduli(np.zeros((1, 3)), np.ones((1, 3)))
    assert str(e.value) == "wave direction 0 is zero or not finite"
    assert cli.fails("elastic-fit", path) == f"{path}: {e.value}"
    path.write_text(json.dumps({"waves": [{"n": list(n[k]), "moduli": [1, 1, 1]}
                                          for k in range(8)]}))
    for option, value in [("starts", 0), ("perturbation", -1.0), ("max_evaluations", 0)]:
        with pytest.raises(ValueError) as e:
            gv.fit_wave_moduli(n, moduli, **{option: value})
        from conftest import same_message
        same_message(e.value, cli.fails("elastic-fit", "--%s=%r" % (option.replace("_", "-"),
                                                                     value), path))
    with pytest.raises(ValueError, match="one of moduli or speeds"):
        gv.fit_wave_moduli(n)
    with pytest.raises(ValueError, match=r"moduli must have shape \(k, 3\)"):
        gv.fit_wave_moduli(n, np.ones((8, 2)))
    with pytest.raises(ValueError, match="moduli must be 8 x 3, got 7 x 3"):
        gv.fit_wave_moduli(n, np.ones((7, 3)))
    with pytest.raises(ValueError, match="not perpendicular"):
        gv.fit_engineering_moduli(shear_normals=n, shear_directions=n, shear=np.ones(8))
    with pytest.raises(ValueError, match=r"n must have shape \(k, 2\) or \(k, 3\)"):
        gv.fit_wave_moduli(np.ones((3, 4)), np.ones((3, 4)))
    with pytest.raises(ValueError, match="give young_directions with young"):
        gv.fit_engineering_moduli(young_directions=n)


def test_inverse_tool_runs_small(tmp_path):
    """tools/inverse_wave_speeds.py, both kinds of data, small: exact data give A_G back."""
    for data in ("waves", "moduli"):
        out = tmp_path / f"{data}.json"
        r = subprocess.run([sys.executable, os.path.join(SOURCE, "tools",
                                                         "inverse_wave_speeds.py"),
                            "--dim", "3", "--data", data, "--crystals-count", "2",
                            "--packings", "1", "--n", "16", "--ks", "15", "--sigmas", "0",
                            "--crystals", os.path.join(SOURCE, "data", "crystals_2015.json.gz"),
                            "--json", str(out)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        rows = json.loads(out.read_text())["rows"]
        assert {row["kind"] for row in rows} <= {"crystal", "packing"} and rows
        for row in rows:
            assert row["A_G_median"] < 1e-8 and row["undetermined"] == 0, row
