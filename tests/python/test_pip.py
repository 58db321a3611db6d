"""pip (issue 33): `pip wheel --no-build-isolation` and `pip install --no-build-isolation` of the
repository build the module with the project's CMake (setup.py) and install it into a fresh
virtual environment with the system's packages; imported there from outside the tree it is the
CLI's version and computes. The module of this tree is taken as it is (GRANVOX_BUILD_DIR), so
the test builds nothing twice."""
import os
import subprocess
import sys

from conftest import SOURCE

import granvox


def env_without_tree():
    """The environment of this test, without the tree's module on the path: what the venv's
    interpreter imports must be its own."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["GRANVOX_BUILD_DIR"] = os.path.dirname(os.path.dirname(granvox.__file__))
    env["PIP_NO_INDEX"] = "1"  # nothing from the network
    return env


def venv(path):
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(path)],
                   check=True)
    return path / "bin" / "python"


SCRIPT = """
import sys, granvox
assert granvox.__file__.startswith(sys.prefix), (granvox.__file__, sys.prefix)
p = granvox.jam(dim=2, n=16, pressure=1e-3, seed=1)
assert abs(p.pressure() / 1e-3 - 1) < 1e-3
print(granvox.__version__)
"""


def check_installed(python, tmp_path, cli):
    run = subprocess.run([str(python), "-c", SCRIPT], cwd=tmp_path, env=env_without_tree(),
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "granvox " + run.stdout.strip() == cli.run("--version").stdout.strip()


def test_wheel_then_install(tmp_path, cli):
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-build-isolation", "--no-deps",
                    "-w", str(dist), SOURCE], check=True, env=env_without_tree(),
                   capture_output=True)
    wheels = list(dist.glob("granvox-*.whl"))
    assert len(wheels) == 1, list(dist.iterdir())
    python = venv(tmp_path / "v1")
    subprocess.run([str(python), "-m", "pip", "install", "--no-deps", str(wheels[0])], check=True,
                   env=env_without_tree(), capture_output=True)
    check_installed(python, tmp_path, cli)


def test_pip_install_from_the_tree(tmp_path, cli):
    python = venv(tmp_path / "v2")
    r = subprocess.run([str(python), "-m", "pip", "install", "--no-build-isolation", "--no-deps",
                        SOURCE], env=env_without_tree(), capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    check_installed(python, tmp_path, cli)
