/// @file anisotropy.hpp  Closed-form orientation averages of elastic moduli and the anisotropy
/// measures G_DC, G_AC, B_DC, U_DC, U_AC, A_G, A_C (paper Sec. II C) and A^U, for D = 2 and 3.
///
/// R(Q) = e(Q) : C : e(Q) is the energy density of a unit probe strain e rotated by Q
/// (paper Eq. (10)). Its Haar mean and variance follow from the harmonic decomposition of C
/// (derivation in docs/ANISOTROPY.md): with C = C_0 + C_2 + C_4 (isotropic, second-order and
/// fourth-order harmonic parts, mutually orthogonal under the full contraction), Schur
/// orthogonality on SO(D) gives
///   mean R = lambda (tr e)^2 + 2 mu |e|^2,
///   var R  = <C_2, P_2>-term / dim H_2 + |C_4|^2 |P_4|^2 / dim H_4,       P = e (x) e,
/// with dim H_2 = 5, dim H_4 = 9 in 3D and dim H_l = 2 in 2D. Each measure costs O(D^4) flops.
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>

#include "granvox/core/enum_names.hpp"
#include "granvox/tensor/voigt.hpp"

namespace granvox {

/// How the shear probe of G_DC, G_AC is normalised (docs/PHYSICS.md section 5, docs/ANISOTROPY.md).
enum class convention {
    /// Standard engineering convention: the shear probe is Gamma_6 with engineering shear strain
    /// gamma = 1, so G_DC is the Voigt-averaged shear modulus (mu for an isotropic solid).
    engineering,
    /// The convention that reproduces the paper's printed closed forms and its crystal table: the
    /// shear probe has tensor shear strain e_xy = e_yx = 1 (engineering 2), so G_DC = 4 mu.
    paper,
};

inline constexpr enum_names<convention, 2> convention_names{
    "convention", {{{convention::engineering, "engineering"}, {convention::paper, "paper"}}}};

/// Name of a convention as accepted on the command line.
inline std::string_view to_string(convention c) {
    return convention_names.name(c);
}

/// Parses "engineering" or "paper"; throws std::invalid_argument otherwise.
inline convention parse_convention(std::string_view s) {
    return convention_names.parse(s);
}

/// Orientation mean and standard deviation of the response to one probe.
template <class T>
struct orientation_stats {
    T mean;  ///< Haar average of R (paper Eq. (13))
    T stdev; ///< square root of the Haar variance of R (paper Eq. (14))
};

/// The shear and compressive anisotropy of one elastic tensor (paper Sec. II C).
template <class T>
struct anisotropy_measures {
    T G_DC; ///< mean shear response (normalisation set by the convention)
    T G_AC; ///< standard deviation of the shear response
    T B_DC; ///< response to isotropic compression Gamma_C = (Gamma_1 + ... + Gamma_D)/D
    T U_DC; ///< mean response to uniaxial compression Gamma_1
    T U_AC; ///< standard deviation of the uniaxial response
    T A_G;  ///< G_AC / G_DC (NaN when G_DC <= 0)
    T A_C;  ///< U_AC / sqrt(G_DC B_DC) (NaN when G_DC <= 0 or B_DC <= 0)
    /// A_G is defined (G_DC > 0: a mean shear response that resists; a ratio to a mean that
    /// is zero or of the wrong sign is no measure of anisotropy). Near jamming a packing may have
    /// G_DC <= 0.
    bool A_G_defined;
    /// A_C is defined (G_DC > 0 and B_DC > 0). Boundary-stabilised tensors may violate this.
    bool A_C_defined;
};

/// Voigt/Reuss averages and the universal anisotropy index.
template <class T>
struct voigt_reuss {
    T G_V, G_R; ///< Voigt (strain) and Reuss (stress) averaged shear moduli
    T K_V, K_R; ///< Voigt and Reuss averaged bulk moduli (2D: area bulk modulus)
    /// A^U = n G_V/G_R + K_V/K_R - (n + 1), n = D(D+1)/2 - 1 deviatoric directions:
    /// 3D 5 G_V/G_R + K_V/K_R - 6 (Ranganathan & Ostoja-Starzewski 2008); 2D 2 G_V/G_R +
    /// K_V/K_R - 3, the same construction on the 3-dimensional space of 2D strains.
    /// A^U = 0 exactly for isotropy and A^U >= 0 for every positive-definite C.
    T A_U;
    /// C is invertible and G_R, K_R > 0; otherwise A_U is NaN (G_R, K_R are 0 when C is
    /// singular).
    bool defined;
};

namespace detail {

/// Invariants of the harmonic decomposition A = A_0 + A_2 + A_4 of a fourth-order tensor with
/// elasticity symmetries, given by its tensor components in Voigt layout (A_mn = A_ijkl for
/// (i,j) = pair m, (k,l) = pair n). With the deviators d~ = dev A_ijkk and v~ = dev A_ikjk, in 3D
/// A_2 = T1(x) + T2(y) where T1(h) = d (x) h + h (x) d, T2(h) = the four-term symmetrisation of
/// d (x) h, and (x, y) solve [3 4; 2 5] [x; y] = [d~; v~] (docs/ANISOTROPY.md); in 2D d~ = v~.
template <class T>
struct harmonic_parts {
    T lambda, mu; ///< isotropic part lambda d_ij d_kl + mu (d_ik d_jl + d_il d_jk)
    T dd, vv, dv; ///< d~:d~, v~:v~, d~:v~
    T norm2_4;    ///< |A_4|^2 under the full contraction
};

template <int D, class T>
harmonic_parts<T> decompose(const voigt_matrix<D, T>& A) {
    constexpr int n = voigt_size<D>;
    harmonic_parts<T> h{};
    T a = 0, b = 0, full = 0;
    for (int m = 0; m < n; ++m) {
        for (int k = 0; k < n; ++k) {
            full += T(multiplicity<D>(m) * multiplicity<D>(k)) * A(m, k) * A(m, k);
            if (m < D && k < D)
                a += A(m, k); // A_iikk
        }
        b += T(multiplicity<D>(m)) * A(m, m); // A_ikik
    }
    // Symmetric traces d_ij = A_ijkk, v_ij = A_ikjk, stored by Voigt index.
    voigt_vector<D, T> d, v;
    for (int m = 0; m < n; ++m) {
        const auto [i, j] = voigt<D>.pair[m];
        T dm = 0, vm = 0;
        for (int k = 0; k < D; ++k) {
            dm += A(m, k);
            vm += A(voigt<D>.index[i][k], voigt<D>.index[j][k]);
        }
        d[m] = dm;
        v[m] = vm;
    }
    // Frobenius products of deviators: dev p : dev q = p : q - tr p tr q / D.
    auto dev_dot = [](const voigt_vector<D, T>& p, const voigt_vector<D, T>& q) {
        T s = 0, tp = 0, tq = 0;
        for (int m = 0; m < n; ++m)
            s += T(multiplicity<D>(m)) * p[m] * q[m];
        for (int i = 0; i < D; ++i) {
            tp += p[i];
            tq += q[i];
        }
        return s - tp * tq / T(D);
    };
    // [D^2, 2D; D, D^2 + D] [lambda; mu] = [a; b]
    const T det = T(D * D * (D - 1) * (D + 2));
    h.lambda = (a * T(D * D + D) - T(2 * D) * b) / det;
    h.mu = (T(D * D) * b - T(D) * a) / det;
    const T norm2_0 = h.lambda * a + T(2) * h.mu * b;
    h.dd = dev_dot(d, d);
    T norm2_2;
    if constexpr (D == 3) {
        h.vv = dev_dot(v, v);
        h.dv = dev_dot(d, v);
        // |A_2|^2 = 2 d~:x + 4 v~:y with x = (5 d~ - 4 v~)/7, y = (3 v~ - 2 d~)/7.
        norm2_2 = (T(10) * h.dd + T(12) * h.vv - T(16) * h.dv) / T(7);
    } else {
        // In 2D the two traces share one deviator and T2 = 2 T1 on it: A_2 = T1(d~/2).
        h.vv = h.dv = h.dd;
        norm2_2 = h.dd;
    }
    // |A_4|^2 = |A|^2 - |A_0|^2 - |A_2|^2 by orthogonality. The difference of squares carries an
    // error eps |A|^2: relative to |A_4|^2 below 1e-12 when |A_4|^2 > 1e-3 |A|^2 (the common
    // case, 150 flops in 3D); else A_4 is formed entry by entry (below, 3x the cost). At
    // |A_4| = 1e-8 |A - A_0| the difference alone was wrong by 100 % (2D G_AC sees only A_4).
    const T by_difference = full - norm2_0 - norm2_2;
    if (by_difference > T(1e-3) * full) {
        h.norm2_4 = by_difference;
        return h;
    }
    // A_4 = A - A_0 - A_2 itself, A_2 = T1(x) + T2(y), T1(h) = d (x) h + h (x) d, T2(h)_ijkl = d_ik
    // h_jl + d_il h_jk + d_jk h_il + d_jl h_ik; in 2D A_2 = T1(d~ / 2).
    auto deviator = [](const voigt_vector<D, T>& p) {
        mat<D, T> m;
        for (int i = 0; i < D; ++i)
            for (int j = 0; j < D; ++j)
                m(i, j) = p[voigt<D>.index[i][j]];
        return mat<D, T>(m - mat<D, T>::Identity() * (m.trace() / T(D)));
    };
    mat<D, T> x, y = mat<D, T>::Zero();
    if constexpr (D == 3) {
        const mat<D, T> dd = deviator(d), vd = deviator(v);
        x = (T(5) * dd - T(4) * vd) / T(7);
        y = (T(3) * vd - T(2) * dd) / T(7);
    } else {
        x = deviator(d) / T(2);
    }
    auto delta = [](int i, int j) { return i == j ? T(1) : T(0); };
    T n4 = 0;
    for (int m = 0; m < n; ++m) {
        const auto [i, j] = voigt<D>.pair[m];
        for (int k2 = 0; k2 < n; ++k2) {
            const auto [k, l] = voigt<D>.pair[k2];
            const T iso = h.lambda * delta(i, j) * delta(k, l) +
                          h.mu * (delta(i, k) * delta(j, l) + delta(i, l) * delta(j, k));
            const T second = delta(i, j) * x(k, l) + x(i, j) * delta(k, l) + delta(i, k) * y(j, l) +
                             delta(i, l) * y(j, k) + delta(j, k) * y(i, l) + delta(j, l) * y(i, k);
            const T r = A(m, k2) - iso - second;
            n4 += T(multiplicity<D>(m) * multiplicity<D>(k2)) * r * r;
        }
    }
    h.norm2_4 = n4;
    return h;
}

/// A - (the isotropic tensor with Lame constants lambda0 = A_12, mu0 = A_(D+1)(D+1), read off
/// single entries of A; see isotropic_reference). The difference has the anisotropic
/// parts of A, is exactly zero for an exactly isotropic A, and keeps round-off relative to the
/// anisotropy rather than to |A|.
template <int D, class T>
voigt_matrix<D, T> remove_isotropic_reference(const voigt_matrix<D, T>& A, T lambda0, T mu0) {
    voigt_matrix<D, T> dA = A;
    for (int m = 0; m < D; ++m) {
        for (int k = 0; k < D; ++k)
            dA(m, k) -= lambda0;
        dA(m, m) -= T(2) * mu0;
    }
    for (int m = D; m < voigt_size<D>; ++m)
        dA(m, m) -= mu0;
    return dA;
}

/// The (lambda0, mu0) of remove_isotropic_reference: single entries, so that an exactly isotropic
/// tensor is reproduced exactly.
template <int D, class T>
std::pair<T, T> isotropic_reference(const voigt_matrix<D, T>& A) {
    return {A(0, 1), A(D, D)};
}

/// Constants of a probe strain e that enter the mean and variance of R.
template <int D, class T>
struct probe {
    T tr2;        ///< (tr e)^2
    T norm2;      ///< e : e
    T xx, yy, xy; ///< x:x, y:y, x:y of the second-order part of P = e (x) e (3D)
    T dd;         ///< d~:d~ of P (2D)
    T n4;         ///< |P_4|^2

    explicit probe(const mat<D, T>& e) {
        voigt_matrix<D, T> P;
        for (int m = 0; m < voigt_size<D>; ++m)
            for (int k = 0; k < voigt_size<D>; ++k)
                P(m, k) = e(voigt<D>.pair[m][0], voigt<D>.pair[m][1]) *
                          e(voigt<D>.pair[k][0], voigt<D>.pair[k][1]);
        const harmonic_parts<T> h = decompose<D, T>(P);
        tr2 = e.trace() * e.trace();
        norm2 = e.squaredNorm();
        // x = (5 d~ - 4 v~)/7, y = (3 v~ - 2 d~)/7
        xx = (T(25) * h.dd - T(40) * h.dv + T(16) * h.vv) / T(49);
        yy = (T(9) * h.vv - T(12) * h.dv + T(4) * h.dd) / T(49);
        xy = (T(23) * h.dv - T(10) * h.dd - T(12) * h.vv) / T(49);
        dd = h.dd;
        n4 = h.norm2_4;
    }
};

/// Mean and standard deviation of R for a tensor whose decomposition is known;
/// `dc` is the decomposition of C minus the isotropic reference (lambda0, mu0).
template <int D, class T>
orientation_stats<T> stats(const harmonic_parts<T>& dc, T lambda0, T mu0, const probe<D, T>& p) {
    using std::sqrt;
    const T mean = (dc.lambda + lambda0) * p.tr2 + T(2) * (dc.mu + mu0) * p.norm2;
    T var;
    if constexpr (D == 3) {
        // f(Q) = 2 d~:(Q x_P Q^T) + 4 v~:(Q y_P Q^T); Schur on the 5-dimensional H_2.
        var = (T(4) * dc.dd * p.xx + T(16) * dc.vv * p.yy + T(16) * dc.dv * p.xy) / T(5) +
              dc.norm2_4 * p.n4 / T(9);
    } else {
        var = dc.dd * p.dd / T(2) + dc.norm2_4 * p.n4 / T(2);
    }
    using std::max;
    return {mean, sqrt(max(T(0), var))};
}

/// Decomposition of C - isotropic_reference(C), and the reference itself.
template <int D, class T>
struct reduced_tensor {
    T lambda0, mu0;
    harmonic_parts<T> parts;
    explicit reduced_tensor(const voigt_matrix<D, T>& C) {
        std::tie(lambda0, mu0) = isotropic_reference<D, T>(C);
        parts = decompose<D, T>(remove_isotropic_reference<D, T>(C, lambda0, mu0));
    }
    orientation_stats<T> stats(const probe<D, T>& p) const {
        return detail::stats<D, T>(parts, lambda0, mu0, p);
    }
};

/// Shear probe with tensor shear strain s on the last Voigt pair (3D xy, 2D xy).
template <int D, class T>
mat<D, T> shear_probe(T s) {
    mat<D, T> e = mat<D, T>::Zero();
    e(0, 1) = e(1, 0) = s;
    return e;
}

template <int D, class T>
mat<D, T> uniaxial_probe() {
    mat<D, T> e = mat<D, T>::Zero();
    e(0, 0) = T(-1);
    return e;
}

/// The probes of a convention, built once per (D, T, convention).
template <int D, class T>
struct probe_set {
    probe<D, T> shear;
    probe<D, T> uniaxial;
    explicit probe_set(convention c)
        : shear(shear_probe<D, T>(c == convention::paper ? T(1) : T(0.5))),
          uniaxial(uniaxial_probe<D, T>()) {}
    static const probe_set& get(convention c) {
        static const probe_set eng(convention::engineering);
        static const probe_set pap(convention::paper);
        return c == convention::paper ? pap : eng;
    }
};

} // namespace detail

/// Haar mean and standard deviation of R = e(Q) : C : e(Q) for any symmetric probe strain e.
template <int D, class T>
orientation_stats<T> orientation_average(const voigt_matrix<D, T>& C, const mat<D, T>& e) {
    return detail::reduced_tensor<D, T>(C).stats(detail::probe<D, T>(e));
}

/// Response to isotropic compression, B_DC = (1/D^2) sum_{m,n<D} C_mn (orientation invariant).
template <int D, class T>
T isotropic_compression_response(const voigt_matrix<D, T>& C) {
    return C.template topLeftCorner<D, D>().sum() / T(D * D);
}

/// A_G, A_C and their flags from the responses G_DC, G_AC, B_DC, U_AC of r: the one rule of
/// when they are defined (A_G: G_DC > 0; A_C: G_DC > 0 and B_DC > 0), NaN where they are not.
template <class T>
void set_ratios(anisotropy_measures<T>& r) {
    using std::sqrt;
    constexpr T nan = std::numeric_limits<T>::quiet_NaN();
    r.A_G_defined = r.G_DC > T(0);
    r.A_G = r.A_G_defined ? r.G_AC / r.G_DC : nan;
    r.A_C_defined = r.G_DC > T(0) && r.B_DC > T(0);
    r.A_C = r.A_C_defined ? r.U_AC / sqrt(r.G_DC * r.B_DC) : nan;
}

/// G_DC, G_AC, B_DC, U_DC, U_AC, A_G and A_C of one elastic tensor in the given convention.
template <int D, class T>
anisotropy_measures<T> anisotropy(const voigt_matrix<D, T>& C,
                                  convention conv = convention::engineering) {
    using std::sqrt;
    const auto& probes = detail::probe_set<D, T>::get(conv);
    const detail::reduced_tensor<D, T> c(C);
    const auto g = c.stats(probes.shear);
    const auto u = c.stats(probes.uniaxial);
    anisotropy_measures<T> r{};
    r.G_DC = g.mean;
    r.G_AC = g.stdev;
    r.U_DC = u.mean;
    r.U_AC = u.stdev;
    r.B_DC = isotropic_compression_response<D, T>(C);
    set_ratios(r);
    return r;
}

/// Voigt and Reuss averages and A^U. The Reuss averages use S = C^-1 with the stress probes
/// (unit tensor shear stress; isotropic stress): G_R = 1 / <S'_66>, K_R = 1 / sum_{m,n<D} S_mn.
template <int D, class T>
voigt_reuss<T> voigt_reuss_averages(const voigt_matrix<D, T>& C) {
    constexpr int n = voigt_size<D>;
    constexpr T nan = std::numeric_limits<T>::quiet_NaN();
    voigt_reuss<T> r{};
    r.G_V = orientation_average<D, T>(C, detail::shear_probe<D, T>(T(0.5))).mean;
    r.K_V = isotropic_compression_response<D, T>(C);
    voigt_matrix<D, T> S;
    if (!compliance<D, T>(C, S)) {
        r.G_R = r.K_R = T(0);
        r.A_U = nan;
        r.defined = false;
        return r;
    }
    // Tensor components of S: S_ijkl = S_mn / (f_m f_n), f = multiplicity.
    voigt_matrix<D, T> St;
    for (int m = 0; m < n; ++m)
        for (int k = 0; k < n; ++k)
            St(m, k) = S(m, k) / T(multiplicity<D>(m) * multiplicity<D>(k));
    const T s_shear = orientation_average<D, T>(St, detail::shear_probe<D, T>(T(1))).mean;
    const T s_bulk = S.template topLeftCorner<D, D>().sum();
    r.G_R = T(1) / s_shear;
    r.K_R = T(1) / s_bulk;
    r.defined = r.G_R > T(0) && r.K_R > T(0);
    r.A_U = r.defined ? T(n - 1) * r.G_V * s_shear + r.K_V * s_bulk - T(n) : nan;
    return r;
}

/// Ensemble averages as the paper defines them: A_G = <G_AC>/<G_DC>,
/// A_C = <U_AC>/<sqrt(B_DC G_DC)> (tensors without A_C_defined are left out of A_C; every tensor
/// enters A_G, as in the paper, whatever the sign of its own G_DC).
template <class T>
struct ensemble_anisotropy {
    T sum_G_AC = 0, sum_G_DC = 0, sum_U_AC = 0, sum_sqrt_BG = 0;
    long count = 0, count_C = 0;

    /// Adds one tensor's measures.
    void add(const anisotropy_measures<T>& m) {
        using std::sqrt;
        sum_G_AC += m.G_AC;
        sum_G_DC += m.G_DC;
        ++count;
        if (m.A_C_defined) {
            sum_U_AC += m.U_AC;
            sum_sqrt_BG += sqrt(m.G_DC * m.B_DC);
            ++count_C;
        }
    }
    /// Ensemble shear anisotropy <G_AC>/<G_DC>; NaN when <G_DC> <= 0 (no ensemble of solids).
    T A_G() const {
        return sum_G_DC > T(0) ? sum_G_AC / sum_G_DC : std::numeric_limits<T>::quiet_NaN();
    }
    /// Ensemble compressive anisotropy <U_AC>/<sqrt(B_DC G_DC)>.
    T A_C() const { return sum_U_AC / sum_sqrt_BG; }
};

} // namespace granvox
