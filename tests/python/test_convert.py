"""granvox.convert (issue 33): the CLI's conversions from Python, file for file, and the packings
read by the field's own Python tools: ASE reads the extended XYZ (cell, periodicity, radii), gsd
reads the GSD frame (HOOMD's float32 schema, granvox's exact state logged beside it), and files
those tools write come into granvox."""
import numpy as np
import pytest

from conftest import same_message

import ase.io as ase_io  # python3-ase and python3-gsd: scripts/setup.sh installs them
import gsd.hoomd as gsd_hoomd

# gsd 3 renamed Snapshot to Frame and the modes "rb"/"wb" to "r"/"w"; Debian 12 has gsd 2.7
Frame = getattr(gsd_hoomd, "Frame", None) or gsd_hoomd.Snapshot
READ, WRITE = ("rb", "wb") if hasattr(gsd_hoomd, "Snapshot") else ("r", "w")


@pytest.fixture(scope="module", params=[2, 3])
def jammed(request, tmp_path_factory, gv):
    d = request.param
    path = tmp_path_factory.mktemp("convert") / f"j{d}.h5"
    p = gv.jam(dim=d, n=24, pressure=1e-3, seed=2, protocol="fast", out=str(path))
    return d, path, p


def test_files_equal_the_cli(gv, cli, jammed, tmp_path):
    d, path, _ = jammed
    for ext in ("xyz", "data", "dump", "gsd"):
        report = gv.convert(str(path), str(tmp_path / f"py.{ext}"))
        ref = cli.json("convert", "--in", path, "--out", tmp_path / f"cli.{ext}")
        assert {k: v for k, v in report.items() if k not in ("out", "written")} == \
            {k: v for k, v in ref.items() if k not in ("out", "written")}
        assert (tmp_path / f"py.{ext}").read_bytes() == (tmp_path / f"cli.{ext}").read_bytes()
    assert (tmp_path / "py.table").read_bytes() == (tmp_path / "cli.table").read_bytes()
    # back into HDF5: the same packing as the jammed one, bit for bit
    gv.convert(str(tmp_path / "py.gsd"), str(tmp_path / "back.h5"))
    a, b = gv.read_packing(str(path)), gv.read_packing(str(tmp_path / "back.h5"))
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.radius, b.radius)
    assert np.array_equal(a.cell, b.cell)


def test_errors_are_the_cli_s(gv, cli, jammed, tmp_path):
    d, path, _ = jammed
    gv.convert(str(path), str(tmp_path / "a.gsd"))
    with pytest.raises(gv.OutputError) as e:
        gv.convert(str(path), str(tmp_path / "a.gsd"))
    same_message(e.value, cli.fails("convert", "--in", path, "--out", tmp_path / "a.gsd"))
    gv.convert(str(path), str(tmp_path / "a.gsd"), force=True)
    with pytest.raises(ValueError) as e:
        gv.convert(str(path), str(tmp_path / "a.txt"))
    same_message(e.value, cli.fails("convert", "--in", path, "--out", tmp_path / "a.txt"))
    with pytest.raises(gv.InputError) as e:
        gv.convert(str(path), str(tmp_path / "b.h5"), dim=5 - d)
    same_message(e.value, cli.fails("convert", "--in", path, "--out", tmp_path / "b.h5",
                                    "--dim", 5 - d))


def test_ase_reads_the_extended_xyz(gv, jammed, tmp_path):
    d, path, p = jammed
    gv.convert(str(path), str(tmp_path / "p.xyz"))
    atoms = ase_io.read(str(tmp_path / "p.xyz"))
    assert len(atoms) == 24
    assert list(atoms.pbc) == [True, True, d == 3]
    assert np.array_equal(atoms.cell.array[:d, :d], p.cell.T)  # ASE's rows are the vectors
    assert np.array_equal(atoms.positions[:, :d], p.positions)
    assert np.array_equal(atoms.arrays["radius"], p.radius)
    assert set(atoms.arrays["type"]) == {"S", "L"}
    # and a file ASE writes comes in: its cell, positions and radius array
    atoms.positions[0, 0] += 0.125
    ase_io.write(str(tmp_path / "ase.xyz"), atoms, format="extxyz")
    gv.convert(str(tmp_path / "ase.xyz"), str(tmp_path / "ase.h5"))
    q = gv.read_packing(str(tmp_path / "ase.h5"))
    # ASE prints positions with 8 decimals
    assert np.allclose(q.positions, atoms.positions[:, :d], rtol=0, atol=1e-8)
    assert q.positions[0, 0] != p.positions[0, 0]
    assert np.array_equal(q.radius, p.radius)


def test_gsd_reads_the_frame_and_writes_one_granvox_reads(gv, jammed, tmp_path):
    d, path, p = jammed
    gv.convert(str(path), str(tmp_path / "p.gsd"))
    with gsd_hoomd.open(str(tmp_path / "p.gsd"), READ) as f:
        assert len(f) == 1
        s = f[0]
    assert s.particles.N == 24 and s.configuration.dimensions == d
    box = s.configuration.box
    L = np.diag(p.cell)
    assert np.allclose(box[:d], L, rtol=1e-7) and (d == 3 or box[2] == 0)
    assert s.particles.types == ["S", "L"]
    assert np.array_equal(s.particles.diameter, (2 * p.radius).astype(np.float32))
    # HOOMD's positions: float32, centred in the box, unwrapped by the image flags
    pos = s.particles.position[:, :d].astype(float)
    assert np.all(np.abs(pos) <= L / 2 * (1 + 1e-6))
    assert np.allclose(pos + s.particles.image[:, :d] * L, p.positions, rtol=0, atol=1e-5)
    # unwrapped in HOOMD's own (float32) box, as granvox reads a file without its logged state
    unwrapped = pos + s.particles.image[:, :d] * box[:d].astype(float)
    assert np.array_equal(s.log["particles/granvox/position"][:, :d], p.positions)
    # a frame gsd writes itself (float32, no granvox state) comes in as those float32 numbers
    t = Frame()
    t.configuration.box = box
    t.configuration.dimensions = d
    t.particles.N = 24
    t.particles.position = s.particles.position
    t.particles.image = s.particles.image
    t.particles.diameter = s.particles.diameter
    t.particles.types = ["S", "L"]
    t.particles.typeid = s.particles.typeid
    with gsd_hoomd.open(str(tmp_path / "own.gsd"), WRITE) as f:
        f.append(t)
    gv.convert(str(tmp_path / "own.gsd"), str(tmp_path / "own.h5"))
    q = gv.read_packing(str(tmp_path / "own.h5"))
    assert np.allclose(q.positions, unwrapped, rtol=0, atol=1e-12)
    assert np.array_equal(q.radius, s.particles.diameter.astype(float) / 2)
