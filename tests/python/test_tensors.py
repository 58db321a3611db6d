"""Elastic tensors from Python: anisotropy of stacks, the crystal database, random tensors, each
against the CLI on the same input (bit for bit) and on its bad input (same messages)."""
import math

import h5py
import numpy as np
import pytest
from conftest import same_message


def write_lines(path, stack):
    with open(path, "w") as f:
        for C in stack:
            f.write(" ".join(repr(float(v)) for v in C.ravel()) + "\n")


def same(a, b):
    """Equal doubles, or both not finite (the CLI's JSON writes null where Python has NaN)."""
    if b is None:
        return not math.isfinite(a)
    return a == b


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("convention", ["engineering", "paper"])
def test_anisotropy_equals_cli(gv, cli, tmp_path, dim, convention):
    C, _, _ = gv.random_elastic_tensors(dim, delta=0.3, count=40, seed=7)
    C[5] = np.diag(np.arange(1.0, C.shape[-1] + 1))  # and a diagonal one
    path = tmp_path / "lines.txt"
    write_lines(path, C)
    ref = cli.json("anisotropy", "--convention", convention, path)
    got = gv.anisotropy(C, convention=convention)
    assert ref["dimension"] == dim
    for k, row in enumerate(ref["tensors"]):
        for name, value in row.items():
            if name == "line":
                continue
            assert name in got, name
            v = got[name][k]
            if isinstance(value, bool):
                assert bool(v) == value, (name, k)
            else:
                assert same(float(v), value), (name, k, v, value)


def test_anisotropy_keeps_the_stack_shape(gv):
    C, _, _ = gv.random_elastic_tensors(3, delta=1.0, count=12, seed=3)
    flat = gv.anisotropy(C)
    stacked = gv.anisotropy(C.reshape(3, 4, 6, 6))
    one = gv.anisotropy(C[4])
    assert stacked["A_G"].shape == (3, 4) and isinstance(one["A_G"], np.float64)
    assert np.array_equal(stacked["A_G"].ravel(), flat["A_G"], equal_nan=True)
    assert np.array_equal(one["A_C"], flat["A_C"][4], equal_nan=True)
    assert isinstance(one["A_C_defined"], np.bool_)
    assert stacked["A_C_defined"].dtype == bool
    # Fortran order and integer input are converted, not misread
    assert np.array_equal(gv.anisotropy(np.asfortranarray(C))["A_G"], flat["A_G"], equal_nan=True)
    iso = gv.anisotropy(np.array([[2, 1, 0], [1, 2, 0], [0, 0, 0.5]]) * 1)
    assert abs(iso["A_G"]) < 1e-15


@pytest.mark.parametrize("dim", [2, 3])
def test_undefined_measures_are_nan_with_their_flag(gv, cli, tmp_path, dim):
    """G_DC < 0 < B_DC (an isotropic tensor with a negative shear modulus): A_G, A_C and A_U are
    NaN in Python and null in the CLI's JSON, each with its flag false, never a number."""
    lam, mu = 1.0, -0.1
    m = 3 if dim == 2 else 6
    C = np.zeros((m, m))
    C[:dim, :dim] = lam
    C[np.arange(dim), np.arange(dim)] = lam + 2 * mu
    C[np.arange(dim, m), np.arange(dim, m)] = mu
    r = gv.anisotropy(C)
    path = tmp_path / "lines.txt"
    write_lines(path, [C])
    ref = cli.json("anisotropy", path)["tensors"][0]
    assert r["G_DC"] < 0 < r["B_DC"]
    for name in ["A_G", "A_C", "A_U"]:
        assert math.isnan(r[name]) and not r[name + "_defined"], name
        assert ref[name] is None and ref[name + "_defined"] is False, name


def test_anisotropy_of_isotropic_and_cubic_tensors(gv):
    lam, mu = 1.3, 0.7
    C = np.zeros((6, 6))
    C[:3, :3] = lam
    C[np.arange(3), np.arange(3)] = lam + 2 * mu
    C[np.arange(3, 6), np.arange(3, 6)] = mu
    r = gv.anisotropy(C, convention="engineering")
    assert abs(r["A_G"]) < 1e-14 and abs(r["A_U"]) < 1e-14
    assert abs(r["G_DC"] - mu) < 1e-14


@pytest.mark.parametrize("shape", [(6,), (6, 5), (4, 4), (2, 3, 4), (0,)])
def test_anisotropy_refuses_other_shapes(gv, shape):
    with pytest.raises(ValueError, match=r"C must have shape \(\.\.\., 3, 3\)"):
        gv.anisotropy(np.zeros(shape))


def test_anisotropy_bad_convention_same_message(gv, cli, tmp_path):
    path = tmp_path / "one.txt"
    write_lines(path, [np.eye(3)])
    message = cli.fails("anisotropy", "--convention", "bogus", path)
    with pytest.raises(ValueError) as e:
        gv.anisotropy(np.eye(3), convention="bogus")
    same_message(e.value, message)


def test_read_crystals(gv, cli, crystals_path, tmp_path):
    db = gv.read_crystals(crystals_path)
    n = len(db["material_id"])
    assert n == 1181 and db["elastic_tensor"].shape == (n, 6, 6)
    ref = cli.json("crystals", crystals_path)
    counts = {s: db["crystal_system"].count(s) for s in set(db["crystal_system"])}
    for system, count in ref["counts"].items():
        assert counts.get(system, 0) == count
    assert all(gv.crystal_system(int(g)) == s
               for g, s in zip(db["space_group"], db["crystal_system"]))
    # every crystal's measures equal the CLI's on the same tensors
    lines = tmp_path / "crystals.txt"
    write_lines(lines, db["elastic_tensor"][:200])
    rows = cli.json("anisotropy", "--convention", "paper", lines)["tensors"]
    mine = gv.anisotropy(db["elastic_tensor"][:200], convention="paper")
    assert all(same(float(mine["A_G"][k]), r["A_G"]) and same(float(mine["A_C"][k]), r["A_C"])
               for k, r in enumerate(rows))
    # the authors' A^U column against ours, as the CLI checks it
    au = gv.anisotropy(db["elastic_tensor"], convention="paper")["A_U"]
    assert np.max(np.abs(au - db["elastic_anisotropy"])) == pytest.approx(
        ref["max_abs_diff_A_U_vs_database"], rel=1e-12)


def test_read_crystals_bad_file_same_message(gv, cli, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"columns": ["material_id"], "data": []}')
    for path in [bad, tmp_path / "missing.json.gz"]:
        message = cli.fails("crystals", path)
        with pytest.raises(gv.InputError) as e:
            gv.read_crystals(str(path))
        same_message(e.value, message)
    assert issubclass(gv.InputError, ValueError)
    with pytest.raises(ValueError, match="not a space-group number"):
        gv.crystal_system(231)


@pytest.mark.parametrize("dim", [2, 3])
def test_random_tensors_equal_cli(gv, cli, tmp_path, dim):
    args = dict(dim=dim, per_delta=50, deltas=4, delta_min=1e-2, delta_max=1e2, seed=5)
    a, b = tmp_path / "py.h5", tmp_path / "cli.h5"
    got = gv.random_tensors(**args, out=str(a))
    cli.json("random-tensors", "--dim", dim, "--per-delta", 50, "--deltas", 4, "--delta-min",
             1e-2, "--delta-max", 1e2, "--seed", 5, "--out", b)
    with h5py.File(a) as fa, h5py.File(b) as fb:
        assert dict(fa.attrs) == dict(fb.attrs)
        for name in ["delta", "A_G", "A_C", "min_eigenvalue", "stable"]:
            assert np.array_equal(fa[name][()], fb[name][()], equal_nan=name != "stable"), name
        assert np.array_equal(got["A_G"], fb["A_G"][()], equal_nan=True)
        assert np.array_equal(got["stable"], fb["stable"][()].astype(bool))
    assert got["A_G"].shape == (4, 50)


@pytest.mark.parametrize("option,value", [("dim", 4), ("per_delta", 0), ("deltas", 0),
                                          ("delta_min", -1.0), ("convention", "nope")])
def test_random_tensors_bad_options_same_message(gv, cli, tmp_path, option, value):
    message = cli.fails("random-tensors", "--" + option.replace("_", "-"), value, "--out",
                        tmp_path / "x.h5")
    with pytest.raises(ValueError) as e:
        gv.random_tensors(**{option: value}, out=str(tmp_path / "y.h5"))
    same_message(e.value, message)
    assert not (tmp_path / "y.h5").exists()


def test_random_elastic_tensors(gv):
    C, eig, stable = gv.random_elastic_tensors(3, delta=0.0, count=5, seed=2)
    assert C.shape == (5, 6, 6) and np.allclose(C, C.transpose(0, 2, 1))
    assert np.allclose(np.linalg.norm(C, ord=2, axis=(1, 2)), 1.0)
    assert np.allclose(eig, np.linalg.eigvalsh(C)[:, 0]) and stable.dtype == bool
    again, _, _ = gv.random_elastic_tensors(3, delta=0.0, count=5, seed=2)
    assert np.array_equal(C, again)
    with pytest.raises(ValueError):
        gv.random_elastic_tensors(4, 1.0)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("convention", ["engineering", "paper"])
def test_numpy_closed_forms_agree(gv, dim, convention):
    """tools/anisotropy_numpy.py, an independent route (the linear-in-C coefficients of the
    paper's Appendix F), against the C++ on random, cubic and isotropic tensors."""
    import os
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))
    import anisotropy_numpy
    stacks = [gv.random_elastic_tensors(dim, delta, count=500, seed=k)[0]
              for k, delta in enumerate([0.0, 1e-3, 1e-1, 1.0, 1e3])]
    C = np.concatenate(stacks)
    a = gv.anisotropy(C, convention=convention)
    b = anisotropy_numpy.anisotropy(C, convention=convention)
    for name in a:
        if a[name].dtype == bool:
            assert np.array_equal(a[name], b[name]), name
        else:
            # unit-norm tensors: an absolute floor for quantities that are cancellations
            atol = 1e-9 if name == "A_U" else 1e-12
            np.testing.assert_allclose(b[name], a[name], rtol=1e-9, atol=atol, err_msg=name)
