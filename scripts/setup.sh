#!/usr/bin/env bash
# Install granvox's build/test dependencies from Debian packages (idempotent; fast when all present).
set -euo pipefail

# libclang-rt-14-dev holds Clang's sanitizer runtimes (scripts/test.sh builds with Clang, ASan and
# UBSan); clang only recommends it, and apt-get below installs no recommendations. Open MPI is for
# `mpirun -np K granvox run` (the CLI links it when found; tests/cli/run runs two ranks).
# LAMMPS, python3-gsd and python3-ase are the other codes `granvox convert` is tested against
# (tests/cli/convert.test.sh, tests/python/test_convert.py); pymatgen the crystal code the
# elastic analysis is checked against (tests/python/test_elastic_analysis.py).
packages=(
    cmake ninja-build g++ clang libclang-rt-14-dev clang-format
    libeigen3-dev libspectra-dev
    libsuitesparse-dev libopenblas0-serial
    libboost-dev libboost-iostreams-dev libboost-program-options-dev
    libhdf5-dev zlib1g-dev
    doctest-dev nlohmann-json3-dev
    python3-numpy python3-scipy python3-matplotlib python3-h5py
    pybind11-dev python3-dev python3-pytest
    python3-venv python3-pip python3-setuptools python3-wheel
    libopenmpi-dev openmpi-bin
    lammps python3-gsd python3-ase python3-pymatgen
)

missing=()
for pkg in "${packages[@]}"; do
    status=$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)
    if [[ "$status" != "installed" ]]; then
        missing+=("$pkg")
    fi
done

if ((${#missing[@]} == 0)); then
    exit 0   # everything present: nothing to do
fi

echo "setup.sh: installing ${missing[*]}" >&2
if [[ $(id -u) -eq 0 ]]; then
    sudo=()
elif command -v sudo >/dev/null 2>&1; then
    sudo=(sudo)
else
    echo "setup.sh: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
fi

export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y -q --no-install-recommends "${missing[@]}"
