#!/usr/bin/env python3
"""The zero modes of the empty flexible voxel, as in the paper's Fig. 1c.

Input: the JSON of `granvox voxel-modes --dim D [--plane P] --json`. Left: the sorted eigenvalues
of the voxel's dynamical matrix (the Hessian of its shape energy over the vertex coordinates),
the zero modes marked. Right: the voxel and its deformation (shear) zero mode, drawn as the voxel
displaced along the mode.

usage: /usr/bin/python3 tools/plot_voxel_modes.py MODES.json OUT.png
  e.g. build/cli/granvox voxel-modes --dim 3 --json > modes.json
       /usr/bin/python3 tools/plot_voxel_modes.py modes.json docs/figures/voxel_modes_3d.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def edges(d):
    n = 1 << d
    return [(k, k | (1 << a)) for k in range(n) for a in range(d) if not (k >> a) & 1]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    j = json.load(open(sys.argv[1]))
    d = j["dimension"]
    ev = np.array(j["eigenvalues"])
    scale = np.abs(ev).max()
    zero = np.abs(ev) <= 1e-10 * scale
    p = np.array(j["vertices"])
    m = np.array(j["shear_mode"])
    m = 0.25 * m / np.abs(m).max() * np.ptp(p, axis=0).max() if np.abs(m).max() > 0 else m
    q = p + m

    fig = plt.figure(figsize=(9, 4))
    ax = fig.add_subplot(1, 2, 1)
    k = np.arange(1, ev.size + 1)
    ax.plot(k[~zero], ev[~zero], "o", color="tab:blue", label="non-zero")
    ax.plot(k[zero], np.maximum(np.abs(ev[zero]), 1e-16 * scale), "o", color="tab:red",
            label=f"zero: {j['rigid_modes']} rigid + {j['shear_modes']} shear")
    ax.set_yscale("log")
    ax.set_xlabel("mode")
    ax.set_ylabel("eigenvalue of the dynamical matrix")
    ax.set_title(f"empty FLEX voxel, {d}D, {j['dof']} coordinates")
    ax.legend(loc="lower right", fontsize=8)

    if d == 3:
        ax = fig.add_subplot(1, 2, 2, projection="3d")
        for a, b in edges(3):
            ax.plot(*zip(p[a], p[b]), color="0.6", lw=1)
            ax.plot(*zip(q[a], q[b]), color="tab:red", lw=2)
        ax.set_box_aspect((1, 1, 1))
    else:
        ax = fig.add_subplot(1, 2, 2)
        for a, b in edges(2):
            ax.plot(*zip(p[a], p[b]), color="0.6", lw=1)
            ax.plot(*zip(q[a], q[b]), color="tab:red", lw=2)
        ax.set_aspect("equal")
    ax.set_title(f"shear zero mode ({j['plane']} plane), overlap {j['shear_overlap']:.6f}")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=130)
    print(f"wrote {sys.argv[2]}: {j['zero_modes']} zero modes of {j['dof']}")


if __name__ == "__main__":
    main()
