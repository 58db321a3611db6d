#!/usr/bin/python3
"""Check the closed forms printed in the paper's Appendix F against the integral definitions.

usage: /usr/bin/python3 tools/check_paper_coefficients.py PAPER.tex [DATABASE.json.gz]

PAPER.tex is the LaTeX source of the paper (arXiv); the database defaults to
data/crystals_2015.json.gz.

Every coefficient of the printed (G_AC)^2 and (U_AC)^2 is compared with the exact orientation
quadrature of the corresponding monomial (paper convention: unit tensor shear strain); G_DC and
B_DC are compared on random tensors; then A_C of the crystal database is evaluated with the
correct and with the printed B_DC. Needs numpy (python3-numpy). Independent of the C++ code.
"""
import gzip
import json
import re
import sys
from fractions import Fraction

import numpy as np

if len(sys.argv) < 2:
    sys.exit(__doc__)
TEX = sys.argv[1]
DB = sys.argv[2] if len(sys.argv) > 2 else "data/crystals_2015.json.gz"
VO = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]


def full(c):
    t = np.zeros((3, 3, 3, 3))
    for m, (i, j) in enumerate(VO):
        for n, (k, l) in enumerate(VO):
            for a, b in ((i, j), (j, i)):
                for p, q in ((k, l), (l, k)):
                    t[a, b, p, q] = c[m, n]
    return t


def rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


# exact rule: 9 x 5 x 9 (see docs/ANISOTROPY.md)
ANG = np.arange(9) * 2 * np.pi / 9
U, W = np.polynomial.legendre.leggauss(5)
QS = np.array([rz(a) @ rx(np.arccos(u)) @ rz(b) for a in ANG for u in U for b in ANG])
WS = np.array([w / 2 / 81 for a in ANG for w in W for b in ANG])


def mean_var(c, eps):
    e = np.einsum("qia,ab,qjb->qij", QS, eps, QS)
    r = np.einsum("qij,ijkl,qkl->q", e, full(c), e)
    m = WS @ r
    return m, WS @ (r - m) ** 2


SHEAR = np.zeros((3, 3))
SHEAR[0, 1] = SHEAR[1, 0] = 1.0  # paper convention
UNI = np.diag([-1.0, 0, 0])
IDX = [(m, n) for m in range(6) for n in range(m, 6)]


def unit(k, v=1.0):
    c = np.zeros((6, 6))
    c[k] = c[k[::-1]] = v
    return c


def derived(eps):
    out, single = {}, {k: mean_var(unit(k), eps)[1] for k in IDX}
    for a, ka in enumerate(IDX):
        for kb in IDX[a:]:
            v = single[ka] if ka == kb else mean_var(unit(ka) + unit(kb), eps)[1] - single[ka] - single[kb]
            if abs(v) > 1e-12:
                out[tuple(sorted((ka, kb)))] = Fraction(v).limit_denominator(20000)
    return out


def printed(tex, name):
    i = tex.index("(%s)^2" % name)
    body = tex[i:tex.index("\\end{dmath}", i)]
    out = {}
    for sign, num, cs, den in re.findall(r"([+-]?)\\frac\{(\d+)((?: C_\{\d\d\}(?:\^2)?)+)\}\{(\d+)\}", body):
        keys = []
        for a, b, sq in re.findall(r"C_\{(\d)(\d)\}(\^2)?", cs):
            k = tuple(sorted((int(a) - 1, int(b) - 1)))
            keys += [k, k] if sq else [k]
        key = tuple(sorted(keys))
        out[key] = out.get(key, 0) + Fraction(int(num), int(den)) * (-1 if sign == "-" else 1)
    return out


def main():
    tex = open(TEX).read()
    bad = 0
    for name, eps in (("G_{AC}", SHEAR), ("U_{AC}", UNI)):
        p, d = printed(tex, name), derived(eps)
        diff = [k for k in set(p) | set(d) if p.get(k, 0) != d.get(k, 0)]
        bad += len(diff)
        print(f"({name})^2: {len(p)} printed terms, {len(d)} derived, {len(diff)} mismatches")
        for k in sorted(diff):
            print("   ", k, "printed", p.get(k, 0), "derived", d.get(k, 0))
    rng = np.random.default_rng(1)
    a = rng.normal(size=(6, 6))
    c = a + a.T
    g_printed = 4 / 15 * (c[0, 0] - c[0, 1] - c[0, 2] + c[1, 1] - c[1, 2] + c[2, 2] + 3 * (c[3, 3] + c[4, 4] + c[5, 5]))
    b_printed = (c[0, 0] + 2 * c[0, 1] + 2 * c[0, 2] + 3 * c[1, 1] + 2 * c[1, 2] + 3 * c[2, 2]) / 9
    g_int = mean_var(c, SHEAR)[0]
    b_int = mean_var(c, -np.eye(3) / 3)[0]
    print(f"G_DC printed {g_printed:.15f} integral {g_int:.15f}")
    print(f"B_DC printed {b_printed:.15f} integral {b_int:.15f}  (printed coefficients 3 on C22, C33 are wrong)")
    try:
        d = json.load(gzip.open(DB))
    except OSError:
        print("database not found; skipping crystal check")
        return bad
    col = d["columns"].index("elastic_tensor")
    ac_int, ac_printed, ag = [], [], []
    for row in d["data"]:
        c = np.array(row[col]["data"])
        g, gv = mean_var(c, SHEAR)
        _, uv = mean_var(c, UNI)
        b = c[:3, :3].sum() / 9
        bp = (c[0, 0] + 2 * c[0, 1] + 2 * c[0, 2] + 3 * c[1, 1] + 2 * c[1, 2] + 3 * c[2, 2]) / 9
        ag.append(np.sqrt(gv) / g)
        ac_int.append(np.sqrt(uv) / np.sqrt(g * b))
        ac_printed.append(np.sqrt(uv) / np.sqrt(g * bp))
    for label, x in (("A_G", ag), ("A_C (integral B_DC)", ac_int), ("A_C (printed B_DC)", ac_printed)):
        print(f"{label:22s} = {np.mean(x):.4f} +- {np.std(x):.4f} over {len(x)} crystals")
    return bad


if __name__ == "__main__":
    sys.exit(1 if main() else 0)
