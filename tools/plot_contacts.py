#!/usr/bin/env python3
"""A packing's contact network with its first contact changes highlighted (the paper's Fig. 3a).

Input: one or more pairs PACKING.h5:GROUP RESULT.json, the packing as written by granvox jam,
sweep or tessellate and the output of `granvox rearrangements --in PACKING.h5 --path GROUP --json`
on it. Draws, one panel per pair, the grains (3D: projected on the xy plane), every contact of the
stored state (overlap above the threshold the JSON names) in black, and the contacts the test
changed in red: broken ones solid, made ones dashed (a made contact is a near miss of the stored
state, drawn between the stored positions). Grain-wall contacts are drawn to the foot of the
perpendicular on their face; the walls (and a tessellation's interior walls) in grey.

It checks what it draws: every broken contact of the JSON must be a contact it computed from the
file, every made one must not be (exit 1 otherwise: the key conventions would disagree).

usage: /usr/bin/python3 tools/plot_contacts.py OUT.png PACKING.h5:GROUP RESULT.json
       [PACKING.h5:GROUP RESULT.json ...]
"""
import itertools
import json
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def load(spec):
    path, _, group = spec.partition(":")
    with h5py.File(path, "r") as f:
        g = f[group or "packing"]
        p = {"x": g["positions"][...].astype(float), "r": g["radius"][...].astype(float),
             "cell": g["cell"][...].astype(float), "boundary": g.attrs["boundary"],
             "name": "%s:%s" % (path, group or "packing"),
             "lattice": int(g.attrs.get("lattice", 1))}
        if isinstance(p["boundary"], bytes):
            p["boundary"] = p["boundary"].decode()
        if "vertices" in g:
            p["vertices"] = g["vertices"][...].astype(float)
            p["facets"] = g["mesh/facets"][...]
            p["facet_face"] = g["mesh/facet_face"][...]
            p["edges"] = g["mesh/edges"][...]
            p["voxel_grains"] = (g["voxel_grains"][...] if "voxel_grains" in g
                                 else np.array([len(p["r"])]))
    return p


def contacts(p, threshold):
    """Keys (as granvox rearrangements names them) and segments of every contact."""
    x, r = p["x"], p["r"]
    n, d = x.shape
    out = {}
    periodic = p["boundary"] == "pbc"
    images = list(itertools.product((-1, 0, 1), repeat=d)) if periodic else [(0,) * d]
    for img in images:
        shift = p["cell"] @ np.array(img, dtype=float)
        delta = x[None, :, :] + shift[None, None, :] - x[:, None, :]
        dist = np.linalg.norm(delta, axis=2)
        overlap = 1 - dist / (r[:, None] + r[None, :])
        for i, j in zip(*np.nonzero(overlap > threshold)):
            if j <= i:
                continue  # i < j: the key's order (a grain's own image needs a tiny cell)
            key = "%d-%d" % (i, j)
            if any(img):
                key += " image " + " ".join(str(k) for k in img)
            out[key] = (x[i], x[i] + delta[i, j])
    if "vertices" in p:
        # As the grain-wall term counts them: each grain against the plane of every facet of its
        # own voxel, oriented into that voxel (a facet shared by two voxels is stored pointing
        # into one of them), an overlap 1 - h / r from the distance h to the plane.
        v, n_side = p["vertices"], p["lattice"]
        first = np.concatenate([[0], np.cumsum(p["voxel_grains"])])
        for c in range(n_side ** d):
            at = [(c // n_side ** a) % n_side for a in range(d)]
            corners = {sum((at[a] + ((k >> a) & 1)) * (n_side + 1) ** a for a in range(d))
                       for k in range(2 ** d)}
            centre = v[sorted(corners)].mean(axis=0)
            grains = np.arange(first[c], first[c + 1])
            for f, face in zip(p["facets"], p["facet_face"]):
                if not set(int(k) for k in f) <= corners:
                    continue
                a0 = v[f[0]]
                if d == 2:
                    t = v[f[1]] - a0
                    normal = np.array([-t[1], t[0]])
                else:
                    normal = np.cross(v[f[1]] - a0, v[f[2]] - a0)
                normal /= np.linalg.norm(normal)
                if (centre - a0) @ normal < 0:
                    normal = -normal
                h = (x[grains] - a0) @ normal
                for i, hi in zip(grains, h):
                    if 1 - hi / r[i] > threshold:
                        out["%d-wall %d" % (i, face)] = (x[i], x[i] - hi * normal)
    return out


def wrap(p):
    """Grain centres wrapped into a periodic cell (walls: as they are), and the shift used."""
    if p["boundary"] != "pbc":
        return p["x"], np.zeros_like(p["x"])
    frac = np.linalg.solve(p["cell"], p["x"].T).T
    shift = -np.floor(frac) @ p["cell"].T
    return p["x"] + shift, shift


def panel(ax, p, result):
    thr = result["threshold"]
    found = contacts(p, thr)
    broken, made = set(result["broken"]), set(result["made"])
    bad = sorted(broken - set(found)) + sorted(made & set(found))
    if bad:
        raise SystemExit("plot_contacts.py: %s: %s disagree with the contacts computed from "
                         "the file" % (p["name"], ", ".join(bad)))
    xw, shift = wrap(p)
    ax.add_collection(PatchCollection([Circle(c[:2], rad) for c, rad in zip(xw, p["r"])],
                                      facecolor="0.88", edgecolor="0.55", lw=0.5))
    if "vertices" in p:
        v = p["vertices"]
        ax.add_collection(LineCollection([(v[a][:2], v[b][:2]) for a, b in p["edges"]],
                                         colors="0.4", lw=1.2))
    else:
        c = p["cell"]
        corners = [np.zeros(2), c[:2, 0], c[:2, 0] + c[:2, 1], c[:2, 1], np.zeros(2)]
        ax.plot(*np.array(corners).T, color="0.4", lw=1.2)

    def segment(key, ends):
        i = int(key.split("-")[0])
        a, b = ends
        return (a + shift[i])[:2], (b + shift[i])[:2]

    ax.add_collection(LineCollection([segment(k, e) for k, e in found.items() if k not in broken],
                                     colors="black", lw=0.8))
    ax.add_collection(LineCollection([segment(k, found[k]) for k in broken], colors="red",
                                     lw=2.2))
    # a made contact: between the stored positions of its pair (a near miss there)
    near = []
    for k in made:
        i, rest = k.split("-", 1)
        i = int(i)
        if rest.startswith("wall"):
            near.append((p["x"][i], p["x"][i]))  # drawn as its grain, ringed below
            continue
        parts = rest.split()
        j = int(parts[0])
        img = np.array([int(t) for t in parts[2:]] or [0] * p["x"].shape[1], dtype=float)
        near.append((p["x"][i], p["x"][j] + p["cell"] @ img))
    ax.add_collection(LineCollection([segment(k, e) for k, e in zip(made, near)], colors="red",
                                     lw=2.2, linestyles="dashed"))
    for k in made | broken:
        i = int(k.split("-")[0])
        ax.add_patch(Circle(xw[i][:2], p["r"][i], fill=False, edgecolor="red", lw=1.2))
    what = ("$\\Delta p_b$ = %.2e" % result["dp_b"] if result["test"] == "compress"
            else "$\\Delta\\gamma_b$ = %.2e (%s held)" % (result["dgamma_b"], result["hold"]))
    kind = ("tessellation of %d^%d voxels" % (p["lattice"], result["dimension"])
            if p["lattice"] > 1 else result["boundary"].upper())
    ax.set_title("%s, N = %d, %dD%s\n%s: %d broken, %d made"
                 % (kind, result["grains"], result["dimension"],
                    " (xy projection)" if result["dimension"] == 3 else "", what,
                    len(broken), len(made)), fontsize=10)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_axis_off()
    print("%s: %d contacts drawn, %d broken, %d made" % (p["name"], len(found), len(broken),
                                                        len(made)))


def main():
    args = sys.argv[1:]
    if len(args) < 3 or len(args) % 2 == 0:
        raise SystemExit(__doc__.split("usage: ")[1])
    out, pairs = args[0], list(zip(args[1::2], args[2::2]))
    fig, axes = plt.subplots(1, len(pairs), figsize=(6.5 * len(pairs), 6.5), squeeze=False)
    for ax, (spec, res) in zip(axes[0], pairs):
        with open(res) as f:
            result = json.load(f)
        if not result.get("changed"):
            raise SystemExit("plot_contacts.py: %s found no contact change" % res)
        panel(ax, load(spec), result)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print("wrote", out)


if __name__ == "__main__":
    main()
