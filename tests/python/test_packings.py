"""Packings from Python: jamming, stored packings and moduli against the CLI on the same input
(bit for bit, and the same messages for bad input); energies, forces and Hessians against finite
differences; contacts, minimisation, views of the state, round trips through the files."""
import json
import math

import h5py
import numpy as np
import pytest
from conftest import same_message

# Small packings every test can afford in the sanitizer tree: (dim, n, boundary).
CASES = [(2, 16, "pbc"), (3, 16, "pbc"), (2, 16, "fix"), (3, 16, "fix"), (2, 16, "flex")]


def jam_args(dim, n, boundary, **kw):
    a = dict(dim=dim, n=n, pressure=1e-3, protocol="fast", seed=3, boundary=boundary)
    a.update(kw)
    return a


def cli_args(a):
    out = []
    for k, v in a.items():
        out += ["--" + k.replace("_", "-"), str(v)]
    return out


def h5_contents(path):
    """Every dataset and attribute of a file, by path (the root's too)."""
    items = {}
    with h5py.File(path) as f:
        items["/@"] = {k: v for k, v in f.attrs.items()}

        def visit(name, obj):
            items[name + "@"] = {k: v for k, v in obj.attrs.items()}
            if isinstance(obj, h5py.Dataset):
                items[name] = obj[()]
        f.visititems(visit)
    return items


def assert_same_h5(a, b):
    ca, cb = h5_contents(a), h5_contents(b)
    assert ca.keys() == cb.keys()
    for k in ca:
        x, y = ca[k], cb[k]
        if isinstance(x, dict):
            assert x.keys() == y.keys(), k
            for n in x:
                assert np.array_equal(np.asarray(x[n]), np.asarray(y[n])), (k, n)
        else:
            assert x.dtype == y.dtype and np.array_equal(x, y), k


def assert_same_json(mine, ref):
    """A Python result against the CLI's JSON: equal numbers (NaN where JSON has null), timings
    (seconds*) aside."""
    if isinstance(ref, dict):
        for k, v in ref.items():
            if not k.startswith("seconds"):
                assert k in mine, k
                assert_same_json(mine[k], v)
    elif isinstance(ref, list):
        mine = np.asarray(mine).tolist() if isinstance(mine, np.ndarray) else mine
        assert len(mine) == len(ref)
        for m, r in zip(mine, ref):
            assert_same_json(m, r)
    elif ref is None:
        assert mine is None or not math.isfinite(mine)
    else:
        assert mine == ref, (mine, ref)


@pytest.mark.parametrize("dim,n,boundary", CASES)
def test_jam_equals_cli(gv, cli, tmp_path, dim, n, boundary):
    a = jam_args(dim, n, boundary)
    p = gv.jam(**a, out=str(tmp_path / "py.h5"))
    ref = cli.json("jam", *cli_args(a), "--out", tmp_path / "cli.h5")
    assert_same_h5(tmp_path / "py.h5", tmp_path / "cli.h5")
    assert_same_json(p.info, {k: v for k, v in ref.items() if k in p.info})
    assert (p.dim, p.n, p.boundary) == (dim, n, boundary)
    assert p.pressure() == pytest.approx(1e-3, rel=1e-3)


def test_jam_sweep_and_xyz_equal_cli(gv, cli, tmp_path):
    a = jam_args(2, 16, "pbc", sweep=3, sweep_max=1e-2)
    ps = gv.jam(**a, out=str(tmp_path / "py.h5"), xyz=str(tmp_path / "py.xyz"))
    ref = cli.json("jam", *cli_args(a), "--out", tmp_path / "cli.h5", "--xyz",
                   tmp_path / "cli.xyz")
    assert_same_h5(tmp_path / "py.h5", tmp_path / "cli.h5")
    assert (tmp_path / "py.xyz").read_text() == (tmp_path / "cli.xyz").read_text()
    assert len(ps) == 3 and [p.info["target_pressure"] for p in ps] == \
        [e["target_pressure"] for e in ref["sweep"]]
    for p, e in zip(ps, ref["sweep"]):
        assert_same_json(p.info, {k: v for k, v in e.items() if k in p.info})


def test_hertzian_jam_equals_cli(gv, cli, tmp_path):
    a = jam_args(3, 16, "pbc", potential="hertzian")
    p = gv.jam(**a, out=str(tmp_path / "py.h5"))
    cli.json("jam", *cli_args(a), "--out", tmp_path / "cli.h5")
    assert_same_h5(tmp_path / "py.h5", tmp_path / "cli.h5")
    assert p.potential == "hertzian"


BAD_JAM = [dict(n=3), dict(n=0), dict(pressure=-1.0), dict(pressure=float("inf")), dict(dim=4),
           dict(protocol="slow"), dict(potential="lennard-jones"), dict(boundary="box"),
           dict(boundary="fix", shape="hexagonal"), dict(boundary="fix", angles="90,90"),
           dict(boundary="fix", angles="90,x,90"), dict(shape="triclinic"),
           dict(minimizer="bfgs"), dict(tol=0.0), dict(dt=-1.0), dict(sweep=-1),
           dict(sweep=3, sweep_max=1e-4), dict(flex_plane="ab"), dict(wall_form="round"),
           dict(boundary="fix", potential="hertzian")]


@pytest.mark.parametrize("bad", BAD_JAM, ids=lambda b: ",".join(f"{k}={v}" for k, v in b.items()))
def test_jam_bad_options_same_message(gv, cli, tmp_path, bad):
    a = dict(dim=3, n=8, pressure=1e-3, protocol="fast")
    a.update(bad)
    message = cli.fails("jam", *cli_args(a), "--out", tmp_path / "cli.h5")
    with pytest.raises(ValueError) as e:
        gv.jam(**a, out=str(tmp_path / "py.h5"))
    same_message(e.value, message)
    assert not (tmp_path / "py.h5").exists()


@pytest.fixture(scope="module")
def stored(gv, tmp_path_factory):
    """2D and 3D packing files (PBC, N = 16) and FIX voxels, written by jam."""
    d = tmp_path_factory.mktemp("stored")
    files = {}
    for dim, boundary in [(2, "pbc"), (3, "pbc"), (2, "fix"), (3, "fix")]:
        path = str(d / f"{boundary}{dim}.h5")
        gv.jam(**jam_args(dim, 16, boundary), out=path)
        files[(dim, boundary)] = path
    return files


MODULI = [dict(), dict(method="finite"), dict(method="finite", scheme="central", step=1e-8),
          dict(definition="energy", convention="engineering"), dict(factorisation="simplicial"),
          dict(hessian_eigenvalues=2)]


@pytest.mark.parametrize("options", MODULI, ids=lambda o: ",".join(f"{k}={v}" for k, v in
                                                                     o.items()) or "default")
@pytest.mark.parametrize("key", [(2, "pbc"), (3, "pbc"), (3, "fix")])
def test_moduli_equal_cli(gv, cli, stored, options, key):
    path = stored[key]
    ref = cli.json("moduli", "--in", path, *cli_args(options))
    mine = gv.moduli(path, **options)
    assert_same_json(mine, ref)
    assert mine["C_stress"].shape == ((3, 3) if key[0] == 2 else (6, 6))
    # the same measurement on the packing read into Python
    table = gv.read_packing(path).moduli(**options)
    assert_same_json(table, {k: v for k, v in ref.items() if k in table})


def test_moduli_out_stores_like_cli(gv, cli, stored, tmp_path):
    import shutil
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    shutil.copy(stored[(2, "pbc")], a)
    shutil.copy(stored[(2, "pbc")], b)
    r = gv.moduli(str(a), method="linear", out=True)
    cli.json("moduli", "--in", b, "--out")
    assert r["stored"] == "packing/moduli/linear"
    ca, cb = h5_contents(a), h5_contents(b)
    assert ca.keys() == cb.keys()
    for k in ca:
        if not isinstance(ca[k], dict):
            assert np.array_equal(ca[k], cb[k]), k
        else:
            assert {n for n in ca[k]} == {n for n in cb[k]}, k
            for n in ca[k]:
                if not n.startswith("seconds"):
                    x, y = np.asarray(ca[k][n]), np.asarray(cb[k][n])
                    assert x.dtype == y.dtype, (k, n)
                    assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), (k, n)


BAD_MODULI = [dict(method="exact"), dict(definition="strain"), dict(step=0.0),
              dict(step=float("nan")), dict(scheme="backward"), dict(factorisation="qr"),
              dict(convention="voigt"), dict(hessian_eigenvalues=-1), dict(minimizer="cg"),
              dict(tol=-1.0), dict(dim=4), dict(dim=3), dict(group="sweep/00")]


@pytest.mark.parametrize("bad", BAD_MODULI, ids=lambda b: ",".join(f"{k}={v}" for k, v in
                                                                     b.items()))
def test_moduli_bad_input_same_message(gv, cli, stored, bad):
    path = stored[(2, "pbc")]
    message = cli.fails("moduli", "--in", path,
                        *cli_args({("path" if k == "group" else k): v for k, v in bad.items()}))
    with pytest.raises(ValueError) as e:
        gv.moduli(path, **bad)
    same_message(e.value, message)


def test_moduli_refuses_a_state_off_force_balance_as_the_cli(gv, cli, stored, tmp_path):
    path = tmp_path / "moved.h5"
    with open(stored[(2, "pbc")], "rb") as a, open(path, "wb") as b:
        b.write(a.read())
    with h5py.File(path, "r+") as f:
        x = f["packing/positions"]
        x[...] = x[...] + 1e-3 * np.random.default_rng(3).uniform(-1, 1, x.shape)
    message = cli.fails("moduli", "--in", str(path))
    assert "is not at force balance" in message
    with pytest.raises(gv.InputError) as e:
        gv.moduli(str(path))
    same_message(e.value, message)
    assert gv.moduli(str(path), balance_tol=1.0)["balance_tolerance"] == 1.0


def test_bad_files_same_message(gv, cli, tmp_path, stored):
    empty = tmp_path / "empty.h5"
    with h5py.File(empty, "w") as f:
        f.create_group("other")
    notes = tmp_path / "notes.h5"
    notes.write_text("not HDF5")
    for path in [tmp_path / "missing.h5", empty, notes]:
        message = cli.fails("moduli", "--in", path)
        with pytest.raises(gv.InputError) as e:
            gv.read_packing(str(path))
        same_message(e.value, message)
        with pytest.raises(gv.InputError):
            gv.moduli(str(path))
    with pytest.raises(gv.InputError, match="but dim 3 was asked for"):
        gv.read_packing(stored[(2, "pbc")], dim=3)
    with pytest.raises(gv.OutputError):
        gv.read_packing(stored[(2, "pbc")]).save(str(tmp_path / "no" / "such" / "dir.h5"))


@pytest.mark.parametrize("key", [(2, "pbc"), (3, "pbc"), (3, "fix")])
def test_read_save_round_trip(gv, cli, stored, tmp_path, key):
    p = gv.read_packing(stored[key])
    out = str(tmp_path / "saved.h5")
    p.save(out)
    q = gv.read_packing(out)
    assert np.array_equal(p.positions, q.positions) and np.array_equal(p.radius, q.radius)
    assert np.array_equal(p.cell, q.cell) and np.array_equal(p.vertices, q.vertices)
    assert q.energy() == p.energy() and q.boundary == p.boundary
    assert q.record["results"]["pressure"] == p.pressure()
    # the CLI reads what Python wrote
    assert cli.json("moduli", "--in", out)["N"] == p.n


def random_packing(gv, dim, n, potential="harmonic", seed=0, phi=0.9):
    rng = np.random.default_rng(seed)
    r = np.where(np.arange(n) < n // 2, 0.5, 0.7)
    vol = np.sum(np.pi * r**2) if dim == 2 else np.sum(4 / 3 * np.pi * r**3)
    L = (vol / phi) ** (1 / dim)
    x = rng.uniform(0, L, (n, dim))
    return gv.periodic_packing(L * np.eye(dim), r, x, potential=potential), L, r, x


def fd_check(p, h=1e-6):
    """Central differences of U and g along random directions against g and H."""
    rng = np.random.default_rng(1)
    x0 = p.state.copy()
    g0 = p.gradient()
    H = p.hessian()
    assert H.shape == (p.dof, p.dof) and abs(H - H.T).max() < 1e-12 * abs(H).max()
    for _ in range(3):
        d = rng.normal(size=p.dof)
        d /= np.linalg.norm(d)
        p.state[:] = x0 + h * d
        up, gp = p.energy(), p.gradient()
        p.state[:] = x0 - h * d
        um, gm = p.energy(), p.gradient()
        p.state[:] = x0
        assert (up - um) / (2 * h) == pytest.approx(g0 @ d, rel=1e-6, abs=1e-10)
        np.testing.assert_allclose((gp - gm) / (2 * h), H @ d, rtol=1e-5,
                                   atol=1e-6 * np.abs(H @ d).max())


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("potential", ["harmonic", "hertzian"])
def test_periodic_derivatives_against_finite_differences(gv, dim, potential):
    p, *_ = random_packing(gv, dim, 24, potential)
    fd_check(p)
    np.testing.assert_array_equal(p.forces(), -p.gradient().reshape(-1, dim))
    s = p.stress()
    assert np.allclose(s, s.T) and np.trace(s) / dim == pytest.approx(p.pressure(), rel=1e-14)


def flexible(gv, stored, dim, tmp_path):
    """A FIX voxel's packing read back as a FLEX voxel (the same mesh, its rest shape the cell):
    a flexible-wall scene without the cost of jamming one (granvox.jam(boundary="flex") is
    compared with the CLI in test_jam_equals_cli)."""
    import shutil
    path = tmp_path / f"flex{dim}.h5"
    shutil.copy(stored[(dim, "fix")], path)
    with h5py.File(path, "r+") as f:
        f["packing"].attrs["boundary"] = "flex"
        f["packing"].attrs["flex_plane"] = "xy"
    p = gv.read_packing(str(path))
    assert p.boundary == "flex" and p.free_vertex_count == 0
    return p


@pytest.mark.parametrize("dim,boundary", [(2, "fix"), (3, "fix"), (2, "flex"), (3, "flex")])
def test_walled_derivatives_against_finite_differences(gv, stored, tmp_path, dim, boundary):
    if boundary == "fix":
        p = gv.read_packing(stored[(dim, "fix")])
    else:
        p = flexible(gv, stored, dim, tmp_path)
        p.set_free([True] * len(p.vertices))
        assert p.free_vertex_count == len(p.vertices) and p.dof == dim * (16 + len(p.vertices))
        # off the rest shape, so that the walls' own energy has a gradient too
        p.state[16 * dim:] += np.random.default_rng(2).normal(scale=1e-3, size=p.dof - 16 * dim)
    p.positions *= 1.02   # more overlaps, with the walls too
    fd_check(p)


def test_positions_are_views_of_the_state(gv):
    p, L, r, x = random_packing(gv, 2, 16)
    v = p.positions
    assert v.shape == (16, 2) and np.shares_memory(v, p.state) and np.array_equal(v, x)
    e0 = p.energy()
    v[0] += 0.1                      # moves grain 0
    assert p.positions[0, 0] == x[0, 0] + 0.1 and p.energy() != e0
    p.positions = x                  # copies in
    assert p.energy() == e0 and np.shares_memory(v, p.state)
    q = gv.Packing(p)                # a copy owns its state
    q.positions[0] += 1.0
    assert p.positions[0, 0] == x[0, 0]
    with pytest.raises(ValueError):
        p.positions = np.zeros((3, 2))
    del p
    assert v.sum() == pytest.approx(x.sum() + 0.0)  # the view keeps the state alive


def test_a_non_finite_coordinate_is_refused_by_moduli_and_save(gv, stored, tmp_path):
    # Its pairs compare false, so a NaN grain looked balanced and alone: C = 0, ok (issue 31).
    for key in [(2, "pbc"), (3, "fix")]:
        p = gv.read_packing(stored[key])
        p.positions[3, 1] = float("nan")
        with pytest.raises(ValueError, match=r"non-finite coordinate \(grain 3\)"):
            p.moduli()
        path = tmp_path / "nan.h5"
        with pytest.raises(ValueError, match="non-finite coordinate"):
            p.save(str(path))
        assert not path.exists()


def test_jam_checks_its_output_paths_before_jamming(gv, cli, tmp_path):
    out, xyz = tmp_path / "a.h5", tmp_path / "missing" / "a.xyz"
    with pytest.raises(gv.OutputError, match="the directory '.*missing' does not exist"):
        gv.jam(dim=3, n=64, pressure=1e-6, seed=3, out=str(out), xyz=str(xyz))
    assert not out.exists()  # failed before the jamming, which would have written it


def test_overlaps_deeper_than_the_grains_are_refused_as_by_the_cli(gv, cli, tmp_path):
    """p = 1 squeezes harmonic grains past each other's surfaces: outside the model, refused by
    the library for every route (RuntimeError here, exit 1 with the same message in the CLI)."""
    r = cli.run("jam", "--dim", 2, "--n", 16, "--pressure", 1, "--protocol", "fast",
                "--out", tmp_path / "cli.h5")
    assert r.returncode == 1 and "overlaps deeper than the grains' size" in r.stderr
    with pytest.raises(RuntimeError) as e:
        gv.jam(dim=2, n=16, pressure=1, protocol="fast", out=str(tmp_path / "py.h5"))
    assert str(e.value) == r.stderr.strip().splitlines()[-1][len("granvox jam: "):]
    assert not (tmp_path / "py.h5").exists() and not (tmp_path / "cli.h5").exists()


def test_views_survive_a_new_layout(gv, stored, tmp_path):
    p = flexible(gv, stored, 2, tmp_path)
    old = p.state
    n0 = p.dof
    p.set_free([True] * len(p.vertices))
    assert p.dof > n0 and old.shape == (n0,) and not np.shares_memory(old, p.state)
    assert np.array_equal(old, p.state[:n0])
    p.hold_vertices()
    assert p.dof == n0
    with pytest.raises(ValueError, match="one entry per vertex"):
        p.set_free([True])
    pbc, *_ = random_packing(gv, 2, 8)
    with pytest.raises(ValueError):
        pbc.hold_vertices()


def test_contacts_and_report(gv, stored, cli):
    for key, path in stored.items():
        p = gv.read_packing(path)
        c = p.contacts()
        assert c["n_contacts"] == p.record["results"]["contacts"]
        assert c["n_rattlers"] == p.record["results"]["rattlers"] == c["rattler"].sum()
        assert np.all(c["overlap"] > 0) and c["r"].shape == (len(c["i"]), p.dim)
        grains = c["j"] >= 0
        sigma = p.radius[c["i"][grains]] + p.radius[c["j"][grains]]
        np.testing.assert_allclose(1 - np.linalg.norm(c["r"][grains], axis=1) / sigma,
                                   c["overlap"][grains], rtol=1e-12)
        assert (c["n_wall_contacts"] > 0) == (key[1] == "fix")
        rep = p.report()
        assert rep["contacts"] == c["n_contacts"] and rep["N"] == p.n
        assert rep["isostatic_contacts"] == c["isostatic_contacts"]


def test_minimize_equals_cli(gv, cli, tmp_path):
    p, L, r, x = random_packing(gv, 2, 32, seed=4, phi=0.88)
    x = x - L * np.floor(x / L + 0.5)    # the image the CLI minimises, [-L/2, L/2)
    p.positions = x
    init = tmp_path / "init.txt"
    init.write_text("".join(f"{a!r} {b!r} {c!r}\n" for (a, b), c in zip(x, r)))
    for minimizer in ["fire2", "fire", "lbfgs"]:
        q = gv.Packing(p)
        res = q.minimize(minimizer=minimizer, tol=1e-12)
        r_cli = cli.run("minimize", "--init", init, "--box", repr(L), "--minimizer", minimizer,
                        "--tol", 1e-12, "--json")
        ref = json.loads(r_cli.stdout)
        assert res["status"] == ref["status"] == "converged"
        assert res["iterations"] == ref["iterations"] and res["evaluations"] == ref["evaluations"]
        assert res["energy"] == ref["energy"] and res["max_force"] == ref["max_force"]
        assert np.abs(q.forces()).max() <= 1e-12
    capped = gv.Packing(p).minimize(max_iterations=3)
    assert capped["status"] == "max_iterations" and not capped["converged"]
    assert capped["iterations"] == 3 and capped["diagnosis"]


def test_periodic_packing_bad_input(gv):
    ok = dict(cell=np.eye(2) * 5, radius=np.full(4, 0.5), positions=np.zeros((4, 2)))
    for bad, match in [(dict(cell=np.eye(4)), "2 x 2 or 3 x 3"),
                       (dict(cell=np.diag([5.0, -5.0])), "positive determinant"),
                       (dict(radius=np.full(4, -0.5)), "radii must be positive"),
                       (dict(radius=np.array([0.5, np.nan, 0.5, 0.5])), "non-finite radius"),
                       (dict(positions=np.zeros((3, 2))), r"shape \(4, 2\)"),
                       (dict(positions=np.full((4, 2), np.inf)), "non-finite"),
                       (dict(potential="lj"), "potential must be harmonic or hertzian")]:
        a = dict(ok)
        a.update(bad)
        with pytest.raises(ValueError, match=match):
            gv.periodic_packing(**a)


def test_outputs_and_defaults_follow_the_cli_policy(gv, cli, tmp_path):
    """docs/CLI.md: an existing output is refused unless force=True, with the CLI's message; the
    default protocol is the CLI's (fast); n and pressure are keywords."""
    path = tmp_path / "p.h5"
    p = gv.jam(dim=2, n=8, pressure=1e-2, out=str(path))
    with pytest.raises(gv.OutputError) as e:
        gv.jam(dim=2, n=8, pressure=1e-2, out=str(path))
    same_message(e.value, cli.fails("jam", "--dim", 2, "--n", 8, "--pressure", 1e-2,
                                    "--out", path))
    q = gv.jam(dim=2, n=8, pressure=1e-2, out=str(path), force=True)
    assert np.array_equal(p.positions, q.positions)
    ref = cli.json("jam", "--dim", 2, "--n", 8, "--pressure", 1e-2, "--out", tmp_path / "c.h5")
    assert ref["protocol"] == "fast"
    assert np.array_equal(p.positions, gv.read_packing(str(tmp_path / "c.h5")).positions)
    with pytest.raises(TypeError):
        gv.jam(2, 8, 1e-2)


def test_save_refuses_an_existing_file_unless_forced(gv, tmp_path):
    p = gv.jam(dim=2, n=8, pressure=1e-2)
    path = tmp_path / "s.h5"
    p.save(str(path))
    with pytest.raises(gv.OutputError, match="exists \\(give force to overwrite it\\)"):
        p.save(str(path))
    p.save(str(path), force=True)
    assert np.array_equal(gv.read_packing(str(path)).positions, p.positions)
