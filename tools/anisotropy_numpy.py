"""Anisotropy measures of stacks of elastic tensors in numpy: a second route to granvox's C++.

`anisotropy(C, convention)` returns, for an array C of Voigt matrices of shape (..., 3, 3) (2D,
order xx yy xy) or (..., 6, 6) (3D, order xx yy zz yz xz xy; engineering shear strains, so
C_mn = C_ijkl), the quantities of `granvox.anisotropy` (include/granvox/tensor/anisotropy.hpp and
report.hpp; definitions in docs/PHYSICS.md section 5 and docs/ANISOTROPY.md):
G_DC, G_AC, B_DC, U_DC, U_AC, A_G, A_G_defined, A_C, A_C_defined and the Voigt-Reuss quantities A_U,
A_U_defined, G_V, G_R, K_V, K_R, plus min_eigenvalue, each an array of shape C.shape[:-2].

The route differs from the C++ one. The C++ takes the Haar mean and variance of the probe
response R(Q) = e(Q) : C : e(Q) from the harmonic decomposition of C. Here R(Q) = r(Q) . c is
linear in the independent Voigt entries c of C (6 in 2D, 21 in 3D), so over orientations
    mean R = mu . c,    var R = c^T M c,    mu = <r>,  M = <(r - mu)(r - mu)^T>,
with constant rational coefficients for each probe: the printed closed forms of the paper's
Appendix F ((F1), (F3), (F4): 66 and 75 distinct nonzero coefficients in 3D). They are generated
once per probe from an exact quadrature on SO(D) of the definition (below) and rounded to their
exact rational values; per tensor the cost is one quadratic form in 21 (2D: 6) entries per probe.
As in the C++, an isotropic reference read off single entries is subtracted from C first, so an
exactly isotropic tensor gives exactly zero anisotropy. A^U needs S = C^-1 (np.linalg.inv); which
C count as singular is decided by Eigen's FullPivLU rank test, redone here vectorised. Sums run
in a fixed order, so that a tensor gives the same bits alone, in any stack and in any block.

Checked against granvox.anisotropy (tests/python/test_tensors.py): relative differences of
1e-14 to 1e-13 on random (delta 1e-3 ... 1e3), cubic and isotropic tensors, in both conventions
and dimensions, up to ~1e-10 only where a quantity is itself a cancellation (a modulus near zero,
an ill-conditioned C for G_R, K_R, A_U), where both routes carry that error. One exception: the
2D G_AC of the C++ takes |C_4|^2 as a difference of squared norms and so loses relative accuracy
~eps |C - C_iso|^2 / |C_4|^2 when C_4 is small; this route only ~eps |C - C_iso| / |C_4|.
"""
import functools

import numpy as np

# Size s of the shear probe e_xy = e_yx = s of each convention (anisotropy.hpp, probe_set).
SHEAR_PROBE = {"engineering": 0.5, "paper": 1.0}

# Voigt index -> tensor pair (voigt.hpp, voigt_table): diagonal first, then reverse lexicographic.
VOIGT_PAIRS = {2: [(0, 0), (1, 1), (0, 1)],
               3: [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]}

# Common denominators of the exact coefficients mu, M (powers of 2 times 3^2 5^2 7 in 3D).
_DENOMINATOR = {2: 2 ** 12, 3: 2 ** 12 * 3 ** 2 * 5 ** 2 * 7}

# Tensors per block of the stack (anisotropy); any size gives the same results.
BLOCK = 8192


def _haar_rule(dim):
    """Rotations (K, D, D) and weights (K,) integrating polynomials of degree <= 8 in the entries
    of Q exactly over SO(D) (cf. quadrature.hpp, haar_rule; here with more nodes). 2D: 12 uniform
    angles. 3D: Q = R_z(theta) R_x(phi) R_z(psi), 12 uniform theta and psi, which keep only the
    Wigner components D^l_00 = P_l(cos phi), l <= 8, and 6-point Gauss-Legendre in cos phi."""
    n = 12
    a = 2 * np.pi * np.arange(n) / n
    if dim == 2:
        c, s = np.cos(a), np.sin(a)
        return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2), np.full(n, 1 / n)
    u, wu = np.polynomial.legendre.leggauss(6)
    theta, cphi, psi = (x.ravel() for x in np.meshgrid(a, u, a, indexing="ij"))
    weights = np.broadcast_to(wu[None, :, None], (n, u.size, n)).ravel() / (2 * n * n)
    zero, one = np.zeros_like(theta), np.ones_like(theta)

    def rz(t):
        c, s = np.cos(t), np.sin(t)
        return np.stack([np.stack([c, -s, zero], -1), np.stack([s, c, zero], -1),
                         np.stack([zero, zero, one], -1)], -2)

    sphi = np.sqrt(1 - cphi ** 2)
    rx = np.stack([np.stack([one, zero, zero], -1), np.stack([zero, cphi, -sphi], -1),
                   np.stack([zero, sphi, cphi], -1)], -2)
    return rz(theta) @ rx @ rz(psi), weights


def _upper(dim):
    """Row and column indices of the independent (upper-triangular) Voigt entries."""
    return np.triu_indices(len(VOIGT_PAIRS[dim]))


@functools.lru_cache(maxsize=None)
def _probe_forms(dim, probe, s=1.0):
    """(mu, M, tr2, norm2) of a probe: mean R = mu . c and var R = c^T M c over orientations, c
    the upper-triangular Voigt entries of C, and the (tr e)^2, e : e of its isotropic response.
    probe "shear": e_xy = e_yx = s (detail::shear_probe); "uniaxial": e_xx = -1."""
    e = np.zeros((dim, dim))
    if probe == "shear":
        e[0, 1] = e[1, 0] = s
    else:
        e[0, 0] = -1.0
    Q, w = _haar_rule(dim)
    eQ = Q @ e @ Q.transpose(0, 2, 1)
    # Voigt strain of e(Q) with engineering shears (strain_to_voigt), then R(Q) = r(Q) . c
    # with r_mn = (2 - delta_mn) eps_m eps_n for m <= n.
    eps = np.stack([eQ[:, i, j] * (1 if i == j else 2) for i, j in VOIGT_PAIRS[dim]], -1)
    iu, ju = _upper(dim)
    r = eps[:, iu] * eps[:, ju] * np.where(iu == ju, 1.0, 2.0)
    mu = w @ r
    M = ((r - mu) * w[:, None]).T @ (r - mu)
    # The exact coefficients are rationals: round the quadrature's to them.
    L = _DENOMINATOR[dim]
    mu_exact, M_exact = np.round(mu * L) / L, np.round(M * L) / L
    assert np.abs(mu_exact - mu).max() < 1e-12 and np.abs(M_exact - M).max() < 1e-12
    return mu_exact, M_exact, np.trace(e) ** 2, np.sum(e * e)


def _reduced(C, dim):
    """lambda0 = C_12, mu0 = C_(D+1)(D+1) and the upper Voigt entries dc of C minus that isotropic
    tensor (detail::isotropic_reference, remove_isotropic_reference: same operations, so that an
    exactly isotropic C gives exactly zero). dc has shape (entries, N), one row per entry."""
    lam0, mu0 = C[:, 0, 1], C[:, dim, dim]
    dC = C.copy()
    dC[:, :dim, :dim] -= lam0[:, None, None]
    diag = np.arange(C.shape[-1])
    dC[:, diag[:dim], diag[:dim]] -= 2 * mu0[:, None]
    dC[:, diag[dim:], diag[dim:]] -= mu0[:, None]
    iu, ju = _upper(dim)
    return lam0, mu0, np.ascontiguousarray(dC[:, iu, ju].T)


def _combine(coefficients, rows):
    """sum_j coefficients[j] rows[j] over the nonzero coefficients, in a fixed order, so that a
    tensor gives the same bits alone or in any stack (BLAS matrix products need not)."""
    total = np.zeros(rows.shape[1:])
    for j in np.flatnonzero(coefficients):
        total += coefficients[j] * rows[j]
    return total


def _block_sum(C, dim):
    """sum_{m,n<D} C_mn of each matrix of a stack, in a fixed order."""
    return _combine(np.ones(dim * dim), C[:, :dim, :dim].reshape(-1, dim * dim).T)


def _mean(reduced, forms):
    """Haar mean of R (detail::stats): the reference's lambda0 (tr e)^2 + 2 mu0 e:e plus mu . dc."""
    lam0, mu0, dc = reduced
    mu, _, tr2, norm2 = forms
    return lam0 * tr2 + 2 * mu0 * norm2 + _combine(mu, dc)


def _stdev(reduced, forms):
    """Haar standard deviation of R (detail::stats): sqrt(max(0, dc . (M dc))); the isotropic
    reference does not change the variance."""
    dc, M = reduced[2], forms[1]
    Mdc = np.stack([_combine(row, dc) for row in M])
    return np.sqrt(np.maximum(0.0, _combine(np.ones(len(dc)), dc * Mdc)))


def _compliance(C):
    """S = C^-1 for a stack (N, n, n), and whether each C is invertible by the test of compliance()
    in voigt.hpp: Eigen's FullPivLU rank test, every pivot |p_k| > n eps max_k |p_k|.

    The full-pivoting LU is redone here for the test, vectorised over the stack (kept as the last
    axis), with Eigen's pivot choice (the first largest |entry| of the remaining corner in
    column-major order) and its Schur-complement update, so that the pivots and the decision are
    Eigen's. S itself comes from LAPACK (np.linalg.inv); singular C get S = NaN."""
    N, n, _ = C.shape
    A = np.moveaxis(C, 0, -1).copy()  # (n, n, N): each entry a contiguous vector over the stack
    pivots = np.empty((n, N))
    for k in range(n):
        # Eigen's maxCoeff visitor on the corner: column-major scan, moving only to a strictly
        # larger |entry|.
        largest, row, col = np.abs(A[k, k]), np.full(N, k), np.full(N, k)
        for j in range(k, n):
            for i in range(k + (j == k), n):
                a = np.abs(A[i, j])
                larger = a > largest
                largest = np.where(larger, a, largest)
                row = np.where(larger, i, row)
                col = np.where(larger, j, col)
        # Swap rows k <-> row and columns k <-> col (within the corner, all that is used later).
        for i in range(k + 1, n):
            s = row == i
            A[k, k:], A[i, k:] = np.where(s, A[i, k:], A[k, k:]), np.where(s, A[k, k:], A[i, k:])
        for j in range(k + 1, n):
            s = col == j
            A[k:, k], A[k:, j] = np.where(s, A[k:, j], A[k:, k]), np.where(s, A[k:, k], A[k:, j])
        p = pivots[k] = A[k, k]
        f = A[k + 1:, k] / np.where(p != 0, p, 1.0)
        A[k + 1:, k + 1:] -= f[:, None] * A[k, None, k + 1:]
    size = np.abs(pivots)
    invertible = np.all(size > np.finfo(float).eps * n * size.max(axis=0), axis=0)
    C = C.copy()
    C[~invertible] = np.eye(n)
    try:
        S = np.linalg.inv(C)
    except np.linalg.LinAlgError:  # never seen: an exact zero pivot that Eigen's LU avoids
        S = np.linalg.pinv(C)
    S[~invertible] = np.nan
    return S, invertible


def anisotropy(C, convention="engineering", voigt_reuss=True, eigenvalues=True):
    """The anisotropy measures of granvox.anisotropy for a stack C of shape (..., 3, 3) or
    (..., 6, 6), each matrix symmetrised first (report.hpp, analyse). Returns a dict of arrays of
    shape C.shape[:-2]. voigt_reuss=False skips A_U, A_U_defined, G_V, G_R, K_V, K_R (one 6 x 6
    inversion per tensor); eigenvalues=False skips min_eigenvalue."""
    if convention not in SHEAR_PROBE:
        raise ValueError(f"convention must be 'engineering' or 'paper', got {convention!r}")
    C = np.asarray(C, dtype=float)
    n = C.shape[-1] if C.ndim >= 2 else 0
    if C.ndim < 2 or C.shape[-2] != n or n not in (3, 6):
        raise ValueError("C must have shape (..., 3, 3) (2D) or (..., 6, 6) (3D), got "
                         + str(tuple(C.shape)))
    dim = 2 if n == 3 else 3
    lead = C.shape[:-2]
    C = C.reshape(-1, n, n)
    # Blocks of the stack keep the temporaries in cache; the results do not depend on the block.
    parts = [_measures(C[a:a + BLOCK], dim, convention, voigt_reuss, eigenvalues)
             for a in range(0, len(C), BLOCK)]
    if not parts:
        parts = [_measures(C, dim, convention, voigt_reuss, eigenvalues)]
    return {k: np.concatenate([q[k] for q in parts]).reshape(lead) for k in parts[0]}


def _measures(C, dim, convention, voigt_reuss, eigenvalues):
    """The measures of a stack (N, n, n), as 1-d arrays."""
    C = (C + C.transpose(0, 2, 1)) / 2
    reduced = _reduced(C, dim)
    shear = _probe_forms(dim, "shear", SHEAR_PROBE[convention])
    uniaxial = _probe_forms(dim, "uniaxial")

    out = {}
    # anisotropy(): G_DC, G_AC from the shear probe, U_DC, U_AC from the uniaxial one.
    out["G_DC"] = _mean(reduced, shear)
    out["G_AC"] = _stdev(reduced, shear)
    # isotropic_compression_response: B_DC = (1/D^2) sum_{m,n<D} C_mn.
    out["B_DC"] = _block_sum(C, dim) / dim ** 2
    out["U_DC"] = _mean(reduced, uniaxial)
    out["U_AC"] = _stdev(reduced, uniaxial)
    with np.errstate(divide="ignore", invalid="ignore"):
        # A_G = G_AC / G_DC, defined (else NaN) where G_DC > 0.
        out["A_G_defined"] = out["G_DC"] > 0
        out["A_G"] = np.where(out["A_G_defined"], out["G_AC"] / out["G_DC"], np.nan)
        # A_C = U_AC / sqrt(G_DC B_DC), defined (else NaN) where G_DC > 0 and B_DC > 0.
        out["A_C_defined"] = (out["G_DC"] > 0) & (out["B_DC"] > 0)
        gb = np.abs(out["G_DC"] * out["B_DC"])
        out["A_C"] = np.where(out["A_C_defined"], out["U_AC"] / np.sqrt(gb), np.nan)
    if voigt_reuss:
        out.update(_voigt_reuss(C, dim, reduced, out["B_DC"]))
    if eigenvalues:
        # report.hpp, analyse: the smallest eigenvalue of the symmetrised C.
        out["min_eigenvalue"] = np.linalg.eigvalsh(C)[:, 0]
    return out


def _voigt_reuss(C, dim, reduced, B_DC):
    """voigt_reuss_averages: G_V = engineering G_DC, K_V = B_DC; with S = C^-1, G_R = 1/s_shear,
    s_shear the orientation mean of S (tensor components) under a unit tensor shear, and
    K_R = 1/s_bulk, s_bulk = sum_{m,n<D} S_mn; A_U = (n-1) G_V s_shear + K_V s_bulk - n with
    n = D(D+1)/2. Singular C: G_R = K_R = 0; A_U is NaN wherever it is not defined."""
    n = C.shape[-1]
    G_V = _mean(reduced, _probe_forms(dim, "shear", 0.5))
    K_V = B_DC
    S, invertible = _compliance(C)
    f = np.where(np.arange(n) < dim, 1.0, 2.0)  # multiplicity: S_ijkl = S_mn / (f_m f_n)
    St = np.where(invertible[:, None, None], S, 0.0) / np.outer(f, f)
    s_shear = _mean(_reduced(St, dim), _probe_forms(dim, "shear", 1.0))
    s_bulk = np.where(invertible, _block_sum(S, dim), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        G_R = np.where(invertible, 1 / s_shear, 0.0)
        K_R = np.where(invertible, 1 / s_bulk, 0.0)
        defined = invertible & (G_R > 0) & (K_R > 0)
        A_U = np.where(defined, (n - 1) * G_V * s_shear + K_V * s_bulk - n, np.nan)
    return {"A_U": A_U, "A_U_defined": defined,
            "G_V": G_V, "G_R": G_R, "K_V": K_V, "K_R": K_R}
