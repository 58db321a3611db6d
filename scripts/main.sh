#!/usr/bin/env bash
# Main job: build the granvox CLI (Release) and run it on the data shipped in data/.
#   GRANVOX_JOBS  parallel build jobs (default 2)
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
jobs=${GRANVOX_JOBS:-2}

bash scripts/setup.sh

gen=()
[[ -f build/CMakeCache.txt ]] || gen=(-G Ninja) # as scripts/test.sh: an existing tree keeps its own
cmake -S . -B build "${gen[@]}" -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$jobs" --target granvox_cli granvox_python

# The CLI's path as CMake knows it (written at configure time), else the conventional place.
granvox="build/cli/granvox"
if [[ -f build/granvox_cli_path.txt ]]; then
    granvox=$(<build/granvox_cli_path.txt)
fi
if [[ ! -x "$granvox" ]]; then
    echo "main.sh: CLI binary not found at $granvox" >&2
    exit 1
fi

# --- main-job steps -----------------------------------------------------------------------
"$granvox" crystals --convention paper data/crystals_2015.json.gz
# What the crystals' tensors mean in the lab (issue 34): the symmetry class found for each (its
# closest symmetric tensors) against its declared crystal system.
"$granvox" elastic-analysis --crystals data/crystals_2015.json.gz

# >>> ADD FURTHER MAIN-JOB STEPS HERE (one command per step; outputs go under out/, rewritten
# at every run: --force, docs/CLI.md) <<<
mkdir -p out
"$granvox" random-tensors --dim 3 --per-delta 24390 --deltas 41 --seed 1 --out out/random_tensors_3d.h5 --force
"$granvox" random-tensors --dim 2 --per-delta 24390 --deltas 41 --seed 1 --out out/random_tensors_2d.h5 --force
/usr/bin/python3 tools/plot_random_tensors.py out/random_tensors_3d.h5 out/random_tensors_3d.png
/usr/bin/python3 tools/plot_random_tensors.py out/random_tensors_2d.h5 out/random_tensors_2d.png
# Jammed packings (issue 3): 3D and 2D, N = 256, fast protocol, p_t = 1e-4, with a pressure sweep.
"$granvox" jam --dim 3 --n 256 --pressure 1e-4 --seed 1 --protocol fast --out out/packing_3d.h5 --xyz out/packing_3d.xyz --force
"$granvox" jam --dim 2 --n 256 --pressure 1e-7 --seed 1 --protocol fast --sweep 30 --out out/sweep_2d.h5 --force
# Elastic tensors (issue 4): linear response and the paper's finite-strain protocol on the 3D
# packing, and a 2D sweep of 30 pressures with C at each.
"$granvox" moduli --in out/packing_3d.h5 --method linear --out
"$granvox" moduli --in out/packing_3d.h5 --method finite --step 1e-9 --out
"$granvox" sweep --dim 2 --n 64 --seed 1 --protocol fast --out out/moduli_sweep_2d.h5 --force
# Python (issue 13): the same library from /usr/bin/python3 (the module of build/python): the
# crystal table, and eight 3D packings with C by both methods in the A_G-A_C plane.
PYTHONPATH=build/python /usr/bin/python3 examples/python/crystal_table.py data/crystals_2015.json.gz
PYTHONPATH=build/python /usr/bin/python3 examples/python/jam_and_moduli.py --dim 3 --n 64 \
    --pressure 1e-4 --seeds 8 --plot out/AG_AC_3d.png
# Ensembles (issue 15): the embedded default configuration of `granvox run` (2D PBC, N = 16, 32,
# 64, 8 seeds, 9 pressures from 1e-6 to 1e-2, C by linear response at each) into one store.
"$granvox" run --out out/run_2d.h5 --threads "$jobs" --force
