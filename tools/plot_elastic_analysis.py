#!/usr/bin/env python3
"""Pictures of what a modulus tensor means in the lab (issue 34, docs/ANISOTROPY.md): Young's
modulus E(n) and the P-wave speed v_P(n) of a crystal of the database beside a jammed packing at
p N^2 = 1, in 3D as surfaces and equal-area maps of the upper hemisphere (E(n) = E(-n)), in 2D as
polar plots.

usage: PYTHONPATH=build/python /usr/bin/python3 tools/plot_elastic_analysis.py OUT.png
           [--dim 3] [--crystal mp-13] [--n 64] [--seed 1] [--grid 121]
           [--crystals data/crystals_2015.json.gz]

The packing is jammed here (granvox.jam, fast protocol, periodic cell) and its C measured by
linear response; the crystal's C is the database's (GPa; its density is not in the database, so
its speeds are for a density of 1 g/cm^3, i.e. sqrt(GPa / (g/cm^3)) = km/s times sqrt(rho)).
Where C is not positive definite (most packings near jamming), E(n) has poles; the map then shows
the compliance 1/E(n), which stays finite, and says so. The packing's density is its packing
fraction (grains of unit mass density). Every number drawn comes from granvox.directional_moduli
and granvox.wave_modes; the title carries the extremes of granvox.elastic_analysis.
"""
import argparse
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import granvox  # noqa: E402


def hemisphere(grid):
    """Directions of the upper hemisphere on an equal-area (Lambert) grid of the unit disc:
    (X, Y) in the disc of radius sqrt(2) and the direction n of each, NaN outside."""
    s = np.linspace(-np.sqrt(2), np.sqrt(2), grid)
    X, Y = np.meshgrid(s, s)
    r2 = X ** 2 + Y ** 2
    inside = r2 <= 2
    k = np.sqrt(np.clip(1 - r2 / 4, 0, None))
    n = np.stack([k * X, k * Y, 1 - r2 / 2], axis=-1)
    return X, Y, inside, n


def quantity(C, n, density, is_pd):
    """(values, label) of the mapped modulus and the P-wave speed along directions n (k, D)."""
    d = granvox.directional_moduli(C, n)
    E = d["E"] if is_pd else 1 / d["E"]
    v = granvox.wave_modes(C, n, density=density)["speed"][:, 0]
    return E, ("E(n)" if is_pd else "1/E(n)  (C not positive definite)"), v


def tensors(args):
    db = granvox.read_crystals(args.crystals)
    k = db["material_id"].index(args.crystal)
    C = db["elastic_tensor"][k]
    if args.dim == 2:
        C = C[np.ix_([0, 1, 5], [0, 1, 5])]  # the crystal's xy plane (plane strain)
    crystal = (f"{db['formula'][k]} ({args.crystal})" + (" xy plane" if args.dim == 2 else ""),
               (C + C.T) / 2, 1.0)
    p = granvox.jam(dim=args.dim, n=args.n, pressure=1.0 / args.n ** 2, seed=args.seed)
    Cp = p.moduli()["C_stress"]
    packing = (f"packing N = {args.n}, p N^2 = 1", (Cp + Cp.T) / 2, p.packing_fraction())
    return [crystal, packing]


def plot_3d(items, out, grid):
    X, Y, inside, n = hemisphere(grid)
    flat = n[inside]
    fig = plt.figure(figsize=(13, 4.2 * len(items)))
    for row, (name, C, rho) in enumerate(items):
        a = granvox.elastic_analysis(C, density=rho)
        pd = bool(a["positive_definite"])
        E, label, v = quantity(C, flat, rho, pd)
        # 1. E(n) (or 1/E) as a surface r(n) = |E| n over the sphere, coloured by its value.
        ax = fig.add_subplot(len(items), 3, 3 * row + 1, projection="3d")
        th, ph = np.meshgrid(np.linspace(0, np.pi, 60), np.linspace(0, 2 * np.pi, 120))
        dirs = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1)
        Es = quantity(C, dirs.reshape(-1, 3), rho, pd)[0].reshape(th.shape)
        R = np.abs(Es)
        span = (Es.max() - Es.min()) or 1
        ax.plot_surface(R * dirs[..., 0], R * dirs[..., 1], R * dirs[..., 2],
                        facecolors=plt.cm.viridis((Es - Es.min()) / span), linewidth=0,
                        antialiased=False, shade=False)
        ax.set_title(f"{name}\n|{label}| as a surface", fontsize=9)
        ax.set_box_aspect((1, 1, 1))
        # 2, 3. Equal-area maps of the upper hemisphere.
        for col, (values, title) in enumerate([(E, label), (v, "v_P(n)")]):
            ax = fig.add_subplot(len(items), 3, 3 * row + 2 + col)
            img = np.full(X.shape, np.nan)
            img[inside] = values
            m = ax.imshow(img, origin="lower", extent=[X.min(), X.max(), Y.min(), Y.max()],
                          cmap="viridis")
            ax.add_patch(plt.Circle((0, 0), np.sqrt(2), fill=False, color="k", lw=0.5))
            for xy, t in [((np.sqrt(2) * 1.02, 0), "x"), ((0, np.sqrt(2) * 1.02), "y")]:
                ax.annotate(t, xy, fontsize=8)
            ax.set_axis_off()
            extra = (f"E_max/E_min = {a['E_ratio']:.3g}" if col == 0 and pd else
                     f"v_P max/min = {a['v_P_max'] / a['v_P_min']:.3g}" if col == 1 else
                     "E unbounded")
            ax.set_title(f"{title}, equal-area, z up\n{extra}", fontsize=9)
            fig.colorbar(m, ax=ax, shrink=0.8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def plot_2d(items, out, grid):
    theta = np.linspace(0, 2 * np.pi, 4 * grid)
    n = np.stack([np.cos(theta), np.sin(theta)], -1)
    fig = plt.figure(figsize=(9, 4.2 * len(items)))
    for row, (name, C, rho) in enumerate(items):
        a = granvox.elastic_analysis(C, density=rho)
        pd = bool(a["positive_definite"])
        E, label, v = quantity(C, n, rho, pd)
        for col, (values, title) in enumerate([(E, label), (v, "v_P(theta)")]):
            ax = fig.add_subplot(len(items), 2, 2 * row + 1 + col, projection="polar")
            ax.plot(theta, np.abs(values), lw=1.2)
            if not pd and col == 0:
                neg = values < 0
                ax.plot(theta[neg], np.abs(values[neg]), ".", ms=1.5, color="C3",
                        label="< 0")
                ax.legend(fontsize=7, loc="lower right")
            ax.set_title(f"{name}\n{title}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--dim", type=int, default=3, choices=[2, 3])
    ap.add_argument("--crystal", default="mp-13")
    ap.add_argument("--crystals", default=os.path.join("data", "crystals_2015.json.gz"))
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--grid", type=int, default=121)
    args = ap.parse_args()
    try:
        items = tensors(args)
    except ValueError as e:
        sys.exit(f"plot_elastic_analysis: {e}")
    (plot_3d if args.dim == 3 else plot_2d)(items, args.out, args.grid)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
