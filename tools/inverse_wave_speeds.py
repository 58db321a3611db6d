#!/usr/bin/env python3
"""The inverse problem the paper ends on (issue 34, docs/ANISOTROPY.md "From wave speeds back to
C"): C is hard to measure; acoustic experiments give wave speeds along a few directions. Given the
D wave moduli rho v^2 along K directions with relative noise sigma, estimate C by least squares
on the Christoffel equation from several starts, and report how well A_G and A_C come back, for
crystals of the database and for jammed packings at p N^2 = 1.

usage: PYTHONPATH=build/python /usr/bin/python3 tools/inverse_wave_speeds.py
           [--dim 3] [--crystals-count 12] [--packings 6] [--n 32] [--ks 6,9,15,30]
           [--sigmas 0,0.01,0.05] [--starts 6] [--seed 1] [--json OUT.json]

The forward model is granvox.wave_modes (the Christoffel eigenvalues); the fit is scipy's
least_squares (trust-region reflective, numerical Jacobian) on the relative residuals
(M_fit - M_measured) / |M_measured| over the K D moduli, from the isotropic tensor of the mean P
and S moduli and from (starts - 1) random perturbations of it; the best fit is kept. The K
directions are quasi-uniform on the hemisphere (a Fibonacci spiral; 2D: even angles in
[0, pi)), the noise Gaussian and multiplicative, a fixed seed. A packing near jamming can have
wave moduli <= 0 (no propagating wave); they are used as if measured, an idealisation. Output:
per (K, sigma), over the tensors of each kind, the median and 90th percentile of
|A_G fit - A_G| / A_G and of |A_C fit - A_C| / A_C (paper convention), and the smallest K at
which the median A_G error is below 10 %.
"""
import argparse
import json
import sys

import numpy as np
from scipy.optimize import least_squares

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


def unpack(x, V):
    C = np.zeros((V, V))
    C[np.triu_indices(V)] = x
    return C + np.triu(C, 1).T


def fit(measured, n, dim, starts, rng):
    """The C whose wave moduli along n best match `measured` (K, D)."""
    V = 3 if dim == 2 else 6
    scale = np.abs(measured)
    mP, mS = measured[:, 0].mean(), measured[:, 1:].mean()
    lam, mu = mP - 2 * mS, mS
    iso = np.zeros((V, V))
    iso[:dim, :dim] = lam
    iso[range(dim), range(dim)] = lam + 2 * mu
    iso[range(dim, V), range(dim, V)] = mu
    x0 = iso[np.triu_indices(V)]

    def residual(x):
        return ((granvox.wave_modes(unpack(x, V), n)["modulus"] - measured) / scale).ravel()

    best = None
    for s in range(starts):
        start = x0 if s == 0 else x0 + 0.3 * abs(mP) * rng.normal(size=x0.size)
        r = least_squares(residual, start, method="trf", x_scale="jac", max_nfev=400)
        if best is None or r.cost < best.cost:
            best = r
    return unpack(best.x, V)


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
    ap.add_argument("--crystals", default="data/crystals_2015.json.gz")
    ap.add_argument("--crystals-count", type=int, default=12)
    ap.add_argument("--packings", type=int, default=6)
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--ks", default="6,9,15,30")
    ap.add_argument("--sigmas", default="0,0.01,0.05")
    ap.add_argument("--starts", type=int, default=6)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json")
    args = ap.parse_args()
    ks = [int(k) for k in args.ks.split(",")]
    sigmas = [float(s) for s in args.sigmas.split(",")]
    if min(ks) < 1 or min(sigmas) < 0 or args.starts < 1:
        sys.exit("inverse_wave_speeds: K >= 1, sigma >= 0 and starts >= 1 are needed")
    rng = np.random.default_rng(args.seed + 1000)
    items = tensors(args)
    truth = [granvox.anisotropy(C) for _, C in items]
    rows = []
    print(f"{args.dim}D: {sum(k == 'crystal' for k, _ in items)} crystals, "
          f"{sum(k == 'packing' for k, _ in items)} packings at p N^2 = 1 (N = {args.n})")
    print(f"{'kind':8} {'K':>4} {'sigma':>6} {'A_G err median':>15} {'90%':>8} "
          f"{'A_C err median':>15} {'90%':>8}")
    for kind in ("crystal", "packing"):
        for K in ks:
            n = directions(args.dim, K)
            for sigma in sigmas:
                eg, ec = [], []
                for (k, C), t in zip(items, truth):
                    if k != kind or not (t["A_G_defined"] and t["A_C_defined"]):
                        continue
                    exact = granvox.wave_modes(C, n)["modulus"]
                    measured = exact * (1 + sigma * rng.normal(size=exact.shape))
                    a = granvox.anisotropy(fit(measured, n, args.dim, args.starts, rng))
                    eg.append(abs(a["A_G"] - t["A_G"]) / t["A_G"])
                    ec.append(abs(a["A_C"] - t["A_C"]) / t["A_C"])
                if not eg:
                    continue
                row = {"kind": kind, "K": K, "sigma": sigma, "count": len(eg),
                       "A_G_median": float(np.nanmedian(eg)),
                       "A_G_p90": float(np.nanpercentile(eg, 90)),
                       "A_C_median": float(np.nanmedian(ec)),
                       "A_C_p90": float(np.nanpercentile(ec, 90))}
                rows.append(row)
                print(f"{kind:8} {K:4d} {sigma:6.3f} {row['A_G_median']:15.3g} "
                      f"{row['A_G_p90']:8.3g} {row['A_C_median']:15.3g} {row['A_C_p90']:8.3g}")
    for kind in ("crystal", "packing"):
        for sigma in sigmas:
            good = [r["K"] for r in rows if r["kind"] == kind and r["sigma"] == sigma
                    and r["A_G_median"] < 0.1]
            print(f"{kind} sigma {sigma}: median A_G error < 10 % from K = "
                  f"{min(good) if good else 'none of ' + args.ks}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"dim": args.dim, "n": args.n, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
