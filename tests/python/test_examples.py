"""The Python examples (examples/python/), run small, their output checked against the CLI."""
import json
import os
import subprocess
import sys

import pytest

from conftest import SOURCE


def run(script, *args):
    r = subprocess.run([sys.executable, os.path.join(SOURCE, "examples", "python", script),
                        *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_crystal_table_equals_cli(cli, crystals_path):
    mine = json.loads(run("crystal_table.py", crystals_path, "--json"))
    ref = cli.json("crystals", crystals_path)
    assert mine["tensors"] == ref["tensors"] == 1181
    assert all(mine["counts"].get(k, 0) == v for k, v in ref["counts"].items())
    for name in ["A_G", "A_C", "A_U"]:
        assert mine[name]["count"] == ref[name]["count"]
        assert mine[name]["mean"] == pytest.approx(ref[name]["mean"], rel=1e-12)
        assert mine[name]["std"] == pytest.approx(ref[name]["std"], rel=1e-12)
    text = run("crystal_table.py", crystals_path)
    assert "A_G = 0.1492 +- 0.0934   (paper 0.15 +- 0.09)" in text
    assert "A_C = 0.0917 +- 0.0813   (paper 0.09 +- 0.08)" in text


@pytest.mark.parametrize("dim", [2, 3])
def test_jam_and_moduli(tmp_path, dim):
    png = tmp_path / "plane.png"
    out = run("jam_and_moduli.py", "--dim", dim, "--n", 16, "--pressure", 1e-3, "--seeds", 2,
              "--plot", png)
    rows = [line.split() for line in out.splitlines() if not line.startswith("#")]
    assert len(rows) == 2
    for seed, ag_l, ac_l, ag_f, ac_f, diff in rows:
        assert 0 <= float(ag_l) and float(diff) < 1e-3
        # A_G and A_C are ratios of differences of moduli: they move more than C itself
        assert float(ag_f) == pytest.approx(float(ag_l), rel=1e-2)
        assert float(ac_f) == pytest.approx(float(ac_l), rel=1e-2)
    # the summary: counts of defined values, mean and median, the paper's ensemble ratio
    assert "# A_G: defined for 2 of 2 packings; mean " in out and ", median " in out
    assert "# A_C: defined for 2 of 2 packings; mean " in out
    assert "# ensemble A_G = <G_AC>/<G_DC> over all 2 = " in out
    assert png.stat().st_size > 1000


def test_every_public_name_has_a_docstring(gv):
    """help(granvox) reads well: the module, every function, the class, its methods and
    properties carry a text beyond pybind11's signature line."""
    assert len(gv.__doc__.splitlines()) > 10
    def text(obj):
        doc = (getattr(obj, "__doc__", None) or "").strip().splitlines()
        return [line for line in doc[1:] if line.strip()] if doc and "(" in doc[0] else doc
    missing = [n for n in dir(gv) if not n.startswith("_") and callable(getattr(gv, n))
               and not text(getattr(gv, n))]
    for n, member in vars(gv.Packing).items():
        if n.startswith("_") and n != "__init__":
            continue
        if isinstance(member, property):
            if not (member.__doc__ or "").strip():
                missing.append("Packing." + n)
        elif callable(member) and not text(member):
            missing.append("Packing." + n)
    assert not missing, missing


@pytest.mark.parametrize("dim", [2, 3])
def test_designed_tessellation(tmp_path, dim):
    out = run("designed_tessellation.py", "--dim", dim, "--voxels", 3, "--out-dir", tmp_path)
    rows = [line.split() for line in out.splitlines() if not line.startswith("#")]
    assert len(rows) == 3 + 2  # three homogeneous, two layered
    for row in rows:
        kind, difference = row[0], float(row[4])
        if kind == "homogeneous":
            # a copy of one voxel everywhere, the exterior held: exactly the voxel's C
            assert difference < 1e-10
            assert float(row[2]) == pytest.approx(float(row[3]), rel=1e-8)
    summary = [line for line in out.splitlines() if line.startswith("# design:")][0]
    best = float(summary.split("best A_G ")[1].split()[0])
    homogeneous = float(summary.split("best homogeneous ")[1].split(";")[0])
    assert best >= homogeneous
    assert f"{12 * 2 ** dim} grains, {dim}D" in out
