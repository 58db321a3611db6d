"""The library's workflows and models from Python against the CLI: voxel_modes equals
`granvox voxel-modes --json` bit for bit, with the CLI's messages for bad options; a spring
network (docs/FORMAT.md) measured by granvox.moduli equals `granvox moduli --json`."""
import itertools

import h5py
import numpy as np
import pytest

from test_packings import assert_same_json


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
    assert str(e.value) == message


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
    assert str(e.value) == message


def test_rearrangements_refuse_a_network(gv, cli, tmp_path):
    path = str(tmp_path / "net.h5")
    write_square_network(path)
    message = cli.fails("rearrangements", "--in", path)
    with pytest.raises(gv.InputError) as e:
        gv.rearrangements(path)
    assert str(e.value) == message and "rearrangements needs a packing" in message
