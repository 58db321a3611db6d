#!/usr/bin/env python3
"""The inverse problem the paper ends on (issue 34, docs/ANISOTROPY.md "From measurements back to
C"): C is hard to measure; acoustic experiments give wave speeds along a few directions. Given the
D wave moduli rho v^2 along K directions (or Young's modulus E and D - 1 shear moduli G there)
with relative noise sigma, fit C (granvox.fit_wave_moduli, granvox.fit_engineering_moduli) and
report how well A_G and A_C come back, for crystals of the database and for jammed packings at
p N^2 = 1.

usage: PYTHONPATH=build/python /usr/bin/python3 tools/inverse_wave_speeds.py
           [--dim 3] [--data waves|moduli] [--crystals-count 12] [--packings 6] [--n 32]
           [--ks 6,9,15,30] [--sigmas 0,0.01,0.05] [--starts 24] [--min-anisotropy 0.01]
           [--seed 1] [--json OUT.json]

The K directions are quasi-uniform on the half sphere (the upper half of a Fibonacci spiral;
2D: angles k pi / K); for --data moduli the shear planes at each n are spanned by n and D - 1
fixed axes perpendicular to it (3D: n x e_x, or n x e_y where n is near e_x, and n x that). The noise is Gaussian and multiplicative, from a fixed seed. Tensors whose A_G or A_C is
undefined (G_DC <= 0, U_DC <= 0) or below --min-anisotropy (0.01: a relative error of a measure
near 0 says nothing; the basal plane of a hexagonal crystal, a 2D section here, is isotropic) are
left out. A packing near jamming can have wave moduli <= 0
(no propagating wave); they are used as if measured, an idealisation. Output: per (K, sigma),
over the tensors of each kind, the median and 90th percentile (nearest rank) of |A_G fit - A_G| / A_G and of
|A_C fit - A_C| / A_C (paper convention; inf where the fit leaves a measure undefined), the
fraction of fits that the data do not determine or that other tensors fit as well (ambiguous),
and the smallest K from which on the median error is below 10 % with most fits determined.
"""
import argparse
import json
import sys

import numpy as np

import granvox


def directions(dim, k):
    if dim == 2:
        t = np.pi * np.arange(k) / k
        return np.stack([np.cos(t), np.sin(t)], -1)
    i = np.arange(k)
    z = 1 - (i + 0.5) / k  # upper hemisphere: v(n) = v(-n)
    r = np.sqrt(1 - z * z)
    phi = i * np.pi * (3 - np.sqrt(5))
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], -1)


def perpendiculars(n):
    """For each unit n (k, D): D - 1 unit vectors perpendicular to it and to each other."""
    if n.shape[1] == 2:
        return [np.stack([-n[:, 1], n[:, 0]], -1)]
    a = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    u = np.cross(n, a)
    u /= np.linalg.norm(u, axis=1)[:, None]
    return [u, np.cross(n, u)]


def measure(C, n, data, sigma, rng):
    """The measurements of C along n with noise sigma, as keyword arguments of the fit."""
    noise = lambda x: x * (1 + sigma * rng.normal(size=np.shape(x)))  # noqa: E731
    if data == "waves":
        return {"n": n, "moduli": noise(granvox.wave_modes(C, n)["modulus"])}
    ms = perpendiculars(n)
    shear_n = np.concatenate([n] * len(ms))
    shear_m = np.concatenate(ms)
    return {"young_directions": n, "young": noise(granvox.directional_moduli(C, n)["E"]),
            "shear_normals": shear_n, "shear_directions": shear_m,
            "shear": noise(granvox.directional_moduli(C, shear_n, shear_m)["G"])}


def quantile(values, q):
    """The nearest-rank quantile (defined where some errors are inf)."""
    return float(np.quantile(values, q, method="nearest"))


def fit(measured, data, starts):
    if data == "waves":
        return granvox.fit_wave_moduli(**measured, starts=starts)
    return granvox.fit_engineering_moduli(**measured)


def tensors(args):
    out = []
    db = granvox.read_crystals(args.crystals)
    rng = np.random.default_rng(args.seed)
    for k in rng.choice(len(db["elastic_tensor"]), args.crystals_count, replace=False):
        C = db["elastic_tensor"][k]
        if args.dim == 2:
            C = C[np.ix_([0, 1, 5], [0, 1, 5])]
        out.append(("crystal", (C + C.T) / 2))
    for s in range(args.packings):
        p = granvox.jam(dim=args.dim, n=args.n, pressure=1.0 / args.n ** 2, seed=args.seed + s)
        C = p.moduli()["C_stress"]
        out.append(("packing", (C + C.T) / 2))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dim", type=int, default=3, choices=[2, 3])
    ap.add_argument("--data", default="waves", choices=["waves", "moduli"])
    ap.add_argument("--crystals", default="data/crystals_2015.json.gz")
    ap.add_argument("--crystals-count", type=int, default=12)
    ap.add_argument("--packings", type=int, default=6)
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--ks", default="6,9,15,30")
    ap.add_argument("--sigmas", default="0,0.01,0.05")
    ap.add_argument("--starts", type=int, default=24)
    ap.add_argument("--min-anisotropy", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json")
    args = ap.parse_args()
    ks = [int(k) for k in args.ks.split(",")]
    sigmas = [float(s) for s in args.sigmas.split(",")]
    if min(ks) < 1 or min(sigmas) < 0 or args.starts < 1:
        sys.exit("inverse_wave_speeds: K >= 1, sigma >= 0 and starts >= 1 are needed")
    rng = np.random.default_rng(args.seed + 1000)
    def kept(a):  # a relative error needs a measure that is defined and not ~0
        return (a["A_G_defined"] and a["A_C_defined"] and a["A_G"] >= args.min_anisotropy
                and a["A_C"] >= args.min_anisotropy)
    items = [(k, C) for k, C in tensors(args) if kept(granvox.anisotropy(C))]
    truth = [granvox.anisotropy(C) for _, C in items]
    rows = []
    print(f"{args.dim}D, {args.data}: {sum(k == 'crystal' for k, _ in items)} crystals, "
          f"{sum(k == 'packing' for k, _ in items)} packings at p N^2 = 1 (N = {args.n}) "
          f"with A_G and A_C defined and >= {args.min_anisotropy:g}")
    print(f"{'kind':8} {'K':>4} {'sigma':>6} {'A_G err median':>15} {'90%':>8} "
          f"{'A_C err median':>15} {'90%':>8} {'undet.':>7} {'ambig.':>7}")
    for kind in ("crystal", "packing"):
        for K in ks:
            n = directions(args.dim, K)
            for sigma in sigmas:
                eg, ec, undetermined, ambiguous = [], [], 0, 0
                for (k, C), t in zip(items, truth):
                    if k != kind:
                        continue
                    f = fit(measure(C, n, args.data, sigma, rng), args.data, args.starts)
                    undetermined += not f["determined"]
                    ambiguous += f.get("alternatives", 0) > 0
                    if not np.all(np.isfinite(f["C"])):
                        eg.append(np.inf)
                        ec.append(np.inf)
                        continue
                    a = granvox.anisotropy(f["C"])  # a measure the fit leaves undefined: inf
                    eg.append(abs(a["A_G"] - t["A_G"]) / t["A_G"] if a["A_G_defined"] else np.inf)
                    ec.append(abs(a["A_C"] - t["A_C"]) / t["A_C"] if a["A_C_defined"] else np.inf)
                if not eg:
                    continue
                row = {"kind": kind, "K": K, "sigma": sigma, "count": len(eg),
                       "A_G_median": quantile(eg, 0.5), "A_G_p90": quantile(eg, 0.9),
                       "A_C_median": quantile(ec, 0.5), "A_C_p90": quantile(ec, 0.9),
                       "undetermined": undetermined / len(eg), "ambiguous": ambiguous / len(eg)}
                rows.append(row)
                print(f"{kind:8} {K:4d} {sigma:6.3f} {row['A_G_median']:15.3g} "
                      f"{row['A_G_p90']:8.3g} {row['A_C_median']:15.3g} {row['A_C_p90']:8.3g} "
                      f"{row['undetermined']:7.2f} {row['ambiguous']:7.2f}")
    for kind in ("crystal", "packing"):
        for sigma in sigmas:
            for q in ("A_G", "A_C"):
                # The smallest K from which on (every larger K of the list too) the median
                # error is below 10 % and most fits are determined by the data.
                first = None
                for r in sorted((r for r in rows if r["kind"] == kind and r["sigma"] == sigma),
                                key=lambda r: -r["K"]):
                    if r[q + "_median"] >= 0.1 or r["undetermined"] > 0.5:
                        break
                    first = r["K"]
                print(f"{kind} sigma {sigma}: median {q} error < 10 % from K = "
                      f"{first if first is not None else 'none of ' + args.ks}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"dim": args.dim, "data": args.data, "n": args.n, "rows": rows}, f,
                      indent=1)


if __name__ == "__main__":
    main()
