"""The library's workflows and models from Python against the CLI: voxel_modes, rearrangements,
tessellate and design equal their commands' --json bit for bit, with the CLI's messages (in
Python's words) for bad options; a spring network (docs/FORMAT.md) measured by granvox.moduli
equals `granvox moduli --json`; crystal_networks equals `granvox crystal-networks --json`."""
import itertools

import h5py
import numpy as np
import pytest

from test_packings import assert_same_json
from conftest import same_message


@pytest.mark.parametrize("options", [dict(dim=2), dict(dim=3, plane="xy"), dict(dim=3, plane="yz"),
                                     dict(dim=3, shape="triclinic"),
                                     dict(dim=3, angles="80,70,60", plane="xz")],
                         ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()))
def test_voxel_modes_equal_cli(gv, cli, options):
    args = []
    for k, v in options.items():
        args += ["--" + k, str(v)]
    ref = cli.json("voxel-modes", *args)
    mine = gv.voxel_modes(**options)
    assert mine == ref  # the same report: every number bit for bit
    d = options["dim"]
    assert mine["rigid_modes"] == d * (d + 1) // 2 and mine["shear_modes"] == 1


@pytest.mark.parametrize("bad", [dict(dim=4), dict(dim=3, plane="xx"), dict(dim=3, shape="round"),
                                 dict(dim=2, shape="triclinic"), dict(dim=3, angles="90,90")])
def test_voxel_modes_bad_options_same_message(gv, cli, bad):
    args = []
    for k, v in bad.items():
        args += ["--" + k, str(v)]
    message = cli.fails("voxel-modes", *args)
    with pytest.raises(ValueError) as e:
        gv.voxel_modes(**bad)
    same_message(e.value, message)


def write_square_network(path, copies=3, a=1.0, k1=1.0, k2=0.4):
    """The square network with diagonals (docs/FORMAT.md "Spring networks"), bonds by numpy."""
    pos = np.array([[i * a, j * a] for i in range(copies) for j in range(copies)], float)
    cell = copies * a * np.eye(2)
    bonds, images, rest, stiff = [], [], [], []
    for i in range(len(pos)):
        for j in range(i, len(pos)):
            for n in itertools.product(range(-1, 2), repeat=2):
                if i == j:
                    continue  # no self-images at copies >= 3
                l = np.linalg.norm(pos[j] + cell @ np.array(n) - pos[i])
                for dist, k in [(a, k1), (a * 2 ** .5, k2)]:
                    if abs(l - dist) < 1e-9:
                        bonds.append((i, j)); images.append(n); rest.append(l); stiff.append(k)
    with h5py.File(path, "w") as f:
        g = f.create_group("network")
        g.attrs["model"] = "spring_network"
        g.attrs["dimension"] = 2
        g["positions"], g["cell"] = pos, cell
        g["bonds"] = np.array(bonds, dtype=np.int64)
        g["images"] = np.array(images, dtype=np.int64)
        g["rest_length"], g["stiffness"] = np.array(rest), np.array(stiff)


def test_spring_network_moduli_equal_cli(gv, cli, tmp_path):
    path = str(tmp_path / "net.h5")
    write_square_network(path)
    ref = cli.json("moduli", "--in", path)
    mine = gv.moduli(path)
    assert_same_json(mine, ref)
    assert mine["model"] == "spring_network" and mine["potential"] == "springs"
    # the closed form of the square network with diagonals: C11 = k1 + k2, C12 = C66 = k2
    C = np.asarray(mine["C_energy"])
    assert np.allclose(C, [[1.4, 0.4, 0], [0.4, 1.4, 0], [0, 0, 0.4]], rtol=0, atol=1e-12)
    with pytest.raises(gv.InputError, match="spring_network, which is not a granvox.Packing yet"):
        gv.read_packing(path)


@pytest.fixture(scope="module")
def jammed16(gv, tmp_path_factory):
    path = str(tmp_path_factory.mktemp("rearrangements") / "p.h5")
    gv.jam(dim=2, n=16, pressure=1e-3, protocol="fast", seed=3, out=path)
    return path


@pytest.mark.parametrize("options", [dict(increments=12, dp_min=1e-6, dp_max=1e-2),
                                     dict(test="shear", gamma_max=1e-2, precision=0.1),
                                     dict(test="shear", hold="pressure", gamma_max=1e-2,
                                          precision=0.1)],
                         ids=["compress", "shear", "shear-pressure"])
def test_rearrangements_equal_cli(gv, cli, jammed16, options):
    args = []
    for k, v in options.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    r = cli.run("rearrangements", "--in", jammed16, *args, "--json")
    assert r.returncode in (0, 1), r.stderr  # 1: the test did not finish (reported, ok false)
    import json
    ref = json.loads(r.stdout)
    mine = gv.rearrangements(jammed16, **options)
    assert_same_json(mine, ref)
    assert mine["ok"] == (r.returncode == 0)


@pytest.mark.parametrize("bad", [dict(threshold=0.0), dict(test="twist"),
                                 dict(hold="pressure"), dict(dp_min=1e-2, dp_max=1e-3),
                                 dict(precision=1.5)])
def test_rearrangements_bad_options_same_message(gv, cli, jammed16, bad):
    args = []
    for k, v in bad.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    message = cli.fails("rearrangements", "--in", jammed16, *args)
    with pytest.raises(ValueError) as e:
        gv.rearrangements(jammed16, **bad)
    same_message(e.value, message)


def test_rearrangements_refuse_a_network(gv, cli, tmp_path):
    path = str(tmp_path / "net.h5")
    write_square_network(path)
    message = cli.fails("rearrangements", "--in", path)
    with pytest.raises(gv.InputError) as e:
        gv.rearrangements(path)
    same_message(e.value, message)
    assert "rearrangements needs a packing" in message


@pytest.fixture(scope="module")
def voxel_library(gv, tmp_path_factory):
    """2D and 3D libraries of three FIX voxels of 12 grains at pN^2 = 1 (the design test's)."""
    d = tmp_path_factory.mktemp("voxels")
    files = {}
    for dim in (2, 3):
        files[dim] = []
        for seed in (1, 2, 3):
            path = str(d / f"lib{dim}-{seed}.h5")
            gv.jam(dim=dim, n=12, pressure=6.944444e-3, protocol="fast", boundary="fix",
                   minimizer="newton", seed=seed, out=path)
            files[dim].append(path)
    return files


def library_args(files):
    return [a for f in files for a in ("--library", f)]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("options", [dict(), dict(assign="layers", pick=[0, 2]),
                                     dict(free_exterior=1, seed=4),
                                     dict(method="finite", definition="energy"),
                                     dict(hold="all", assign="layers", pick=[0, 2])],
                         ids=["homogeneous", "layers", "free-exterior", "finite", "hold-all"])
def test_tessellate_equals_cli(gv, cli, tmp_path, voxel_library, dim, options):
    files = voxel_library[dim]
    args = []
    for k, v in options.items():
        v = ",".join(map(str, v)) if isinstance(v, list) else v
        args += ["--" + k.replace("_", "-"), str(v)]
    ref = cli.json("tessellate", *library_args(files), *args, "--out", tmp_path / "cli.h5")
    mine = gv.tessellate(files, **options, out=str(tmp_path / "py.h5"))
    assert mine["out"] == str(tmp_path / "py.h5")
    ref["out"] = mine["out"]
    assert_same_json(mine, ref)  # every number bit for bit, C and C_reference among them
    assert mine["moduli"]["C_stress"].shape == ((3, 3) if dim == 2 else (6, 6))
    with h5py.File(tmp_path / "py.h5") as a, h5py.File(tmp_path / "cli.h5") as b:
        for key in ("positions", "radius", "vertices"):
            assert np.array_equal(a["tessellation"][key][()], b["tessellation"][key][()])
    # the stored tessellation reads back as a Packing with the measured C
    p = gv.read_packing(str(tmp_path / "py.h5"), group="tessellation")
    assert p.n == 12 * 2 ** dim


def test_tessellate_map_as_list_or_text(gv, voxel_library):
    files = voxel_library[2]
    a = gv.tessellate(files, assign=[0, 1, 2, 0])
    b = gv.tessellate(files, assign="0,1,2,0")
    for key in ("C_reference", "assignment", "max_force"):
        assert np.array_equal(a[key], b[key])
    assert np.array_equal(a["moduli"]["C_stress"], b["moduli"]["C_stress"])
    assert list(a["assignment"]) == [0, 1, 2, 0] and a["assignment"].dtype == np.int64


SMALL_DESIGN = dict(generations=10, refine_population=4, refine_generations=2, candidates=2,
                    sample=3, exhaustive=0)


@pytest.mark.parametrize("dim", [2, 3])
def test_design_equals_cli(gv, cli, tmp_path, voxel_library, dim):
    files = voxel_library[dim]
    args = []
    for k, v in SMALL_DESIGN.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    ref = cli.json("design", *library_args(files), *args, "--objective", "A_C",
                   "--free-exterior", "1", "--free-seed", "2", "--out", tmp_path / "cli.h5")
    mine = gv.design(files, **SMALL_DESIGN, objective="A_C", free_exterior=1, free_seed=2,
                     out=str(tmp_path / "py.h5"))
    ref["out"] = mine["out"]
    assert_same_json(mine, ref)
    assert mine["best_score"] >= mine["homogeneous_score"]
    with h5py.File(tmp_path / "py.h5") as a, h5py.File(tmp_path / "cli.h5") as b:
        assert np.array_equal(a["tessellation"]["positions"][()],
                              b["tessellation"]["positions"][()])


@pytest.mark.parametrize("command,bad", [
    ("tessellate", dict(n=0)), ("tessellate", dict(free_exterior=-1)),
    ("tessellate", dict(assign="layers", pick=[0])), ("tessellate", dict(assign="0,1")),
    ("tessellate", dict(pick=[7])), ("tessellate", dict(flex_plane="ab")),
    ("tessellate", dict(minimizer="bfgs")), ("tessellate", dict(method="exact")),
    ("design", dict(n=9)), ("design", dict(population=2)), ("design", dict(candidates=0)),
    ("design", dict(objective="target")), ("design", dict(target="C11=1")),
    ("design", dict(objective="target", target="C77=1")), ("design", dict(convention="x"))],
    ids=lambda v: v if isinstance(v, str) else ",".join(f"{k}={x}" for k, x in v.items()))
def test_tessellate_design_bad_options_same_message(gv, cli, voxel_library, command, bad):
    files = voxel_library[2]
    args = []
    for k, v in bad.items():
        v = ",".join(map(str, v)) if isinstance(v, list) else v
        args += ["--" + k.replace("_", "-"), str(v)]
    message = cli.fails(command, *library_args(files), *args)
    with pytest.raises(ValueError) as e:
        getattr(gv, command)(files, **bad)
    same_message(e.value, message)


def test_python_tessellation_session(gv, tmp_path):
    """The session of docs/PYTHON.md, "Tessellations, designs and ensembles", as written there."""
    import os
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        gv.jam(dim=3, n=12, pressure=1e-3, protocol="fast", boundary="fix", sweep=3,
               sweep_max=1e-2, out="voxels.h5")
        t = gv.tessellate("voxels.h5", n=2, assign="layers", pick=[0, 1])
        assert t["moduli"]["C_stress"].shape == (6, 6) and t["C_reference"].shape == (6, 6)
        assert t["C_difference"] >= 0 and t["relaxed"]
        d = gv.design("voxels.h5", n=2, objective="A_G", population=8, generations=4,
                      refine_population=4, refine_generations=1, candidates=2, sample=4,
                      exhaustive=0, out="best.h5")
        assert len(d["best_assignment"]) == 8 and d["best_score"] >= d["homogeneous_score"]
        assert d["search"] == "genetic" and d["space"] == 3 ** 8
        assert gv.read_packing("best.h5", group="tessellation").n == 96
        s = gv.run({"dimension": 2, "n": [8, 12], "seeds": {"count": 2},
                    "pressures": {"min": 1e-4, "max": 1e-2, "count": 2}, "protocol": "fast"},
                   out="ensemble.h5", threads=2)
        assert s["complete"] and s["members"] == 4 and s["failed"] == 0
        with h5py.File("ensemble.h5") as f:
            assert sorted(f["members"]) == ["N000008_seed000001", "N000008_seed000002",
                                            "N000012_seed000001", "N000012_seed000002"]
    finally:
        os.chdir(cwd)


RUN_CONFIG = {"dimension": 2, "n": [8, 12], "seeds": {"first": 1, "count": 2},
              "pressures": {"min": 1e-4, "max": 1e-2, "count": 2}, "protocol": "fast",
              "minimizer": {"name": "fire2"}}


def assert_same_store(a, b):
    """Every dataset and attribute of two run stores equal, bit for bit (NaN equal to NaN),
    timings (names with "seconds") aside."""
    def same(u, v, where):
        u, v = np.asarray(u), np.asarray(v)
        if u.dtype.kind == "f":
            assert np.array_equal(u, v, equal_nan=True), where
        else:
            assert u.dtype == v.dtype and np.array_equal(u, v), where

    def walk(x, y, where):
        assert sorted(x.attrs) == sorted(y.attrs), where
        for k in x.attrs:
            if "seconds" not in k:
                same(x.attrs[k], y.attrs[k], where + "@" + k)
        if isinstance(x, h5py.Group):
            assert sorted(x) == sorted(y), where
            for k in x:
                if "seconds" not in k:
                    walk(x[k], y[k], where + "/" + k)
        else:
            same(x[()], y[()], where)

    with h5py.File(a) as f, h5py.File(b) as g:
        walk(f, g, "")


def test_run_equals_cli(gv, cli, tmp_path):
    import json
    config = tmp_path / "c.json"
    config.write_text(json.dumps(RUN_CONFIG))
    ref = cli.json("run", config, "--out", tmp_path / "cli.h5")
    mine = gv.run(RUN_CONFIG, out=str(tmp_path / "py.h5"), threads=2)
    assert mine["complete"] and mine["members"] == 4 and mine["computed"] == 4
    assert_same_json(mine, {k: v for k, v in ref.items() if k not in ("out", "threads")})
    assert_same_store(tmp_path / "py.h5", tmp_path / "cli.h5")
    assert not (tmp_path / "py.h5.parts").exists()
    # a path to the same file gives the same store
    gv.run(str(config), out=str(tmp_path / "path.h5"))
    assert_same_store(tmp_path / "path.h5", tmp_path / "cli.h5")


def test_run_resumes_as_cli(gv, cli, tmp_path):
    """A time-limited job (max_members) resumed stores what one uninterrupted run stores."""
    import json
    config = tmp_path / "c.json"
    config.write_text(json.dumps(RUN_CONFIG))
    out = str(tmp_path / "r.h5")
    first = gv.run(RUN_CONFIG, out=out, max_members=1)
    assert not first["complete"] and first["computed"] == 1 and first["remaining"] == 3
    assert (tmp_path / "r.h5.parts").is_dir()
    with pytest.raises(ValueError) as e:
        gv.run(RUN_CONFIG, out=out)
    message = cli.fails("run", config, "--out", out)
    same_message(e.value, message)
    assert "holds an unfinished run; resume to continue it" in str(e.value)
    rest = gv.run(RUN_CONFIG, out=out, resume=True)
    assert rest["complete"] and rest["computed"] == 3
    whole = str(tmp_path / "whole.h5")
    gv.run(RUN_CONFIG, out=whole)
    assert_same_store(out, whole)
    again = gv.run(RUN_CONFIG, out=out, resume=True)
    assert again["complete"] and again["computed"] == 0


@pytest.mark.parametrize("bad", [dict(threads=0), dict(threads=2000), dict(max_members=-2)])
def test_run_bad_options_same_message(gv, cli, tmp_path, bad):
    import json
    config = tmp_path / "c.json"
    config.write_text(json.dumps(RUN_CONFIG))
    args = []
    for k, v in bad.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    message = cli.fails("run", config, "--out", tmp_path / "x.h5", *args)
    with pytest.raises(ValueError) as e:
        gv.run(RUN_CONFIG, out=str(tmp_path / "y.h5"), **bad)
    same_message(e.value, message)
    assert not (tmp_path / "y.h5.parts").exists()


def test_run_bad_configuration_same_message(gv, cli, tmp_path):
    import json
    config = tmp_path / "bad.json"
    config.write_text(json.dumps({"n": [7]}))
    message = cli.fails("run", config, "--out", tmp_path / "x.h5")
    with pytest.raises(gv.InputError) as e:
        gv.run(str(config), out=str(tmp_path / "y.h5"))
    assert str(e.value) == message and "field 'n'" in message
    with pytest.raises(gv.InputError, match="field 'n'"):
        gv.run({"n": [7]}, out=str(tmp_path / "y.h5"))


def crystal_structures_path():
    from conftest import SOURCE
    import os
    return os.path.join(SOURCE, "data", "crystal_networks_2015.json.gz")


@pytest.mark.parametrize("options", [dict(only=["mp-101", "mp-10015"], pressures=[0, 1e-5]),
                                     dict(limit=3, bonds="intersection", stiffness="equal",
                                          pressures=[1e-4], copies=1)],
                         ids=["only", "limit"])
def test_crystal_networks_equal_cli(gv, cli, crystals_path, options):
    args = ["--structures", crystal_structures_path(), "--dft", crystals_path]
    for k, v in options.items():
        v = ",".join(map(str, v)) if isinstance(v, list) else str(v)
        args += ["--" + k, v]
    ref = cli.json("crystal-networks", *args)
    mine = gv.crystal_networks(crystal_structures_path(), dft=crystals_path, **options)
    assert mine == ref  # the same report: every number bit for bit


@pytest.mark.parametrize("bad", [dict(bonds="some"), dict(pressures=[-1.0]), dict(copies=0),
                                 dict(only=["mp-0"]), dict(stiffness="soft")])
def test_crystal_networks_bad_options_same_message(gv, cli, bad):
    args = ["--structures", crystal_structures_path()]
    for k, v in bad.items():
        v = ",".join(map(str, v)) if isinstance(v, list) else str(v)
        args += ["--" + k, v]
    message = cli.fails("crystal-networks", *args)
    with pytest.raises(ValueError) as e:
        gv.crystal_networks(crystal_structures_path(), **bad)
    same_message(e.value, message)
