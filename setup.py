"""pip install --no-build-isolation .   (and pip wheel --no-build-isolation .)

The Python module granvox is built by the project's own CMake (python/CMakeLists.txt) with the
system's compiler and Debian's packages (scripts/setup.sh installs them); setuptools only drives
it and puts the module where pip wants it. Nothing is downloaded: --no-build-isolation uses the
system's setuptools and wheel (python3-setuptools, python3-wheel). docs/PYTHON.md, "Installing".

  GRANVOX_BUILD_DIR  an existing, configured CMake tree (absolute path): its module is (re)built there and taken
                     as it is (the tests install the check tree's module this way); default: a
                     Release tree of its own in build-pip/cmake
  GRANVOX_JOBS       parallel build jobs (default 2)
"""
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
# One version: the project's (CMakeLists.txt), which granvox.__version__ and `granvox --version`
# report too.
VERSION = re.search(r"project\(granvox VERSION ([0-9.]+)",
                    (ROOT / "CMakeLists.txt").read_text()).group(1)


class CMakeBuild(build_ext):
    """Builds the one extension, granvox, with CMake instead of setuptools' compiler."""

    def build_extension(self, ext):
        given = os.environ.get("GRANVOX_BUILD_DIR")
        if given and not os.path.isabs(given):
            raise RuntimeError(f"GRANVOX_BUILD_DIR must be an absolute path, not {given!r}")
        tree = Path(given) if given else ROOT / "build-pip" / "cmake"
        if not given:
            subprocess.run(["cmake", "-S", str(ROOT), "-B", str(tree), "-DCMAKE_BUILD_TYPE=Release",
                            "-DGRANVOX_BUILD_TESTS=OFF", "-DGRANVOX_BUILD_CLI=OFF",
                            "-DGRANVOX_BUILD_EXAMPLES=OFF", "-DGRANVOX_BUILD_BENCH=OFF",
                            f"-DPython_EXECUTABLE={sys.executable}"], check=True)
        subprocess.run(["cmake", "--build", str(tree), "--target", "granvox_python", "-j",
                        os.environ.get("GRANVOX_JOBS", "2")], check=True)
        # the module of this interpreter (a reused tree may hold another Python's too)
        built = tree / "python" / ("granvox" + sysconfig.get_config_var("EXT_SUFFIX"))
        if not built.exists():
            raise RuntimeError(f"setup.py: no {built.name} in {built.parent} after the build")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


(ROOT / "build-pip").mkdir(exist_ok=True)  # egg_info's directory must exist
setup(
    name="granvox",
    version=VERSION,
    description="Jammed packings of soft frictionless grains and their elasticity",
    long_description=(ROOT / "README.md").read_text(),
    long_description_content_type="text/markdown",
    python_requires=">=3.9",
    install_requires=["numpy", "scipy"],
    ext_modules=[Extension("granvox", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
    # setuptools' own build and metadata directories, away from the CMake trees in build*/
    options={"build": {"build_base": str(ROOT / "build-pip" / "setuptools")},
             "egg_info": {"egg_base": str(ROOT / "build-pip")}},
)
