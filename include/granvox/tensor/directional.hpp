/// @file directional.hpp  Directional moduli of an elastic tensor and their extremes over
/// directions (docs/ANISOTROPY.md, "Directional moduli"), for D = 2 and 3.
///
/// From the compliance S = C^-1 (Voigt, engineering strains: e = S sigma), for unit vectors n and
/// m perpendicular to n, with a(n) the Voigt stress of the dyad n n^T and b(n, m) that of
/// n m^T + m n^T:
///   Young's modulus            E(n)     = 1 / (a^T S a)              (uniaxial stress along n)
///   linear compressibility     beta(n)  = n . e(I) . n, e(I) = strain of unit hydrostatic stress
///   shear modulus              G(n, m)  = 1 / (b^T S b)              (shear stress on n, m)
///   Poisson's ratio            nu(n, m) = -m . e(a) . m / (a^T S a)  (lateral strain along m)
/// and, from C itself, the longitudinal modulus M(n) = C_ijkl n_i n_j n_k n_l (pymatgen's
/// directional_elastic_mod). In 2D m is n turned by 90 degrees, so G and nu depend on n alone.
/// In 3D, at a fixed n, 1/G and the numerator of nu are quadratic forms in m: their extremes over
/// the plane perpendicular to n are the eigenvalues of 2 x 2 matrices (exact). beta(n) is a
/// quadratic form in n: its extremes are eigenvalues. The global extremes of E, G and nu are
/// found by sampling (400 directions in 3D, 180 in 2D) and a Newton search on rotations from the
/// best samples (tensor/rotation_search.hpp); a test checks them against closed forms (cubic
/// crystals) and dense sampling.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "granvox/tensor/rotation_search.hpp"
#include "granvox/tensor/voigt.hpp"

namespace granvox {

/// The Voigt stress vector of sym(u v^T): components (u_i v_j + u_j v_i) / 2.
template <int D>
voigt_vector<D, double> dyad_stress(const vec<D, double>& u, const vec<D, double>& v) {
    voigt_vector<D, double> s;
    for (int k = 0; k < voigt_size<D>; ++k) {
        const auto [i, j] = voigt<D>.pair[k];
        s[k] = (u[i] * v[j] + u[j] * v[i]) / 2;
    }
    return s;
}

/// The Voigt stress vector of the unit hydrostatic stress (1 on the diagonal).
template <int D>
voigt_vector<D, double> hydrostatic_stress() {
    voigt_vector<D, double> s = voigt_vector<D, double>::Zero();
    s.template head<D>().setOnes();
    return s;
}

/// Young's modulus along n.
template <int D>
double young_modulus(const voigt_matrix<D, double>& S, const vec<D, double>& n) {
    const voigt_vector<D, double> a = dyad_stress<D>(n, n);
    return 1 / a.dot(S * a);
}

/// Linear compressibility along n: the strain along n under unit hydrostatic pressure taken as
/// tension (1/B_V-like: summed over D orthogonal n it gives the volume compressibility).
template <int D>
double linear_compressibility(const voigt_matrix<D, double>& S, const vec<D, double>& n) {
    return dyad_stress<D>(n, n).dot(S * hydrostatic_stress<D>());
}

/// Shear modulus for shear stress in the plane of n and m (m perpendicular to n).
template <int D>
double shear_modulus(const voigt_matrix<D, double>& S, const vec<D, double>& n,
                     const vec<D, double>& m) {
    const voigt_vector<D, double> b = 2 * dyad_stress<D>(n, m);
    return 1 / b.dot(S * b);
}

/// Poisson's ratio: minus the strain along m over the strain along n, under uniaxial stress along
/// n (m perpendicular to n).
template <int D>
double poisson_ratio(const voigt_matrix<D, double>& S, const vec<D, double>& n,
                     const vec<D, double>& m) {
    const voigt_vector<D, double> e = S * dyad_stress<D>(n, n);
    return -dyad_stress<D>(m, m).dot(e) / dyad_stress<D>(n, n).dot(e);
}

/// Longitudinal modulus C_ijkl n_i n_j n_k n_l: the stress along n per unit strain along n with
/// the lateral strains held at zero (the diagonal of the Christoffel matrix along n).
template <int D>
double longitudinal_modulus(const voigt_matrix<D, double>& C, const vec<D, double>& n) {
    const voigt_vector<D, double> e = strain_to_voigt<D, double>(mat<D, double>(n * n.transpose()));
    return e.dot(C * e);
}

/// An extreme value and where it is taken: direction n (and, for G and nu, the direction m).
template <int D>
struct directional_extreme {
    double value = std::numeric_limits<double>::quiet_NaN();
    vec<D, double> n = vec<D, double>::Zero();
    vec<D, double> m = vec<D, double>::Zero();
};

/// The smallest and largest value of one directional quantity.
template <int D>
struct directional_range {
    directional_extreme<D> min, max;
    /// max / min (NaN unless both are positive).
    double ratio() const {
        return min.value > 0 && max.value > 0 ? max.value / min.value
                                              : std::numeric_limits<double>::quiet_NaN();
    }
};

/// The extremes of the four directional moduli of one tensor.
template <int D>
struct directional_extremes {
    directional_range<D> E, beta, G, nu;
    bool positive_definite = false; ///< every eigenvalue of C is > 0 (else E, G may be < 0)
};

namespace detail {

/// The 2 x 2 matrix of the quadratic form m -> m^T A m on the plane perpendicular to n, in the
/// basis (u, n x u), and that basis.
inline std::pair<Eigen::Matrix2d, Eigen::Matrix<double, 3, 2>> in_plane(const mat<3, double>& A,
                                                                        const vec<3, double>& n) {
    Eigen::Matrix<double, 3, 2> B;
    B.col(0) = perpendicular<3>(n);
    B.col(1) = n.cross(B.col(0));
    return {B.transpose() * A * B, B};
}

/// The matrix A(n) with m^T A m = b(n, m)^T S b(n, m) = 1 / G(n, m).
inline mat<3, double> inverse_shear_form(const voigt_matrix<3, double>& S,
                                         const vec<3, double>& n) {
    Eigen::Matrix<double, 6, 3> B; // b = B m
    for (int v = 0; v < 6; ++v) {
        const auto [i, j] = voigt<3>.pair[v];
        for (int k = 0; k < 3; ++k)
            B(v, k) = (j == k ? n[i] : 0.0) + (i == k ? n[j] : 0.0);
    }
    return B.transpose() * S * B;
}

/// The strain tensor under unit uniaxial stress along n: m . e . m is the strain along m.
template <int D>
mat<D, double> uniaxial_strain(const voigt_matrix<D, double>& S, const vec<D, double>& n) {
    return voigt_to_strain<D, double>(voigt_vector<D, double>(S * dyad_stress<D>(n, n)));
}

/// From the frame samples `starts` with the values f takes there, the best of a Newton search on
/// f (minimised) from each of the `refine` best samples whose first columns differ by more than
/// 0.2 rad; `Free` as in minimise_rotation.
template <int D, int Free = rotation_parameters<D>, class F>
rotation_minimum<D> search_from(F&& f, const std::vector<mat<D, double>>& starts,
                                const std::vector<double>& values, int refine) {
    std::vector<std::pair<double, int>> order; // the finite samples (nu is not at a pole of E)
    for (int k = 0; k < int(starts.size()); ++k)
        if (std::isfinite(values[std::size_t(k)]))
            order.push_back({values[std::size_t(k)], k});
    std::sort(order.begin(), order.end());
    std::vector<int> chosen;
    for (const auto& [v, k] : order) {
        if (int(chosen.size()) >= refine)
            break;
        bool distinct = true;
        for (const int c : chosen)
            distinct = distinct &&
                       std::abs(starts[std::size_t(c)].col(0).dot(starts[std::size_t(k)].col(0))) <
                           std::cos(0.2);
        if (distinct)
            chosen.push_back(k);
    }
    rotation_minimum<D> best{starts.front(), std::numeric_limits<double>::infinity(), 0};
    int evaluations = int(starts.size());
    for (const int c : chosen) {
        const rotation_minimum<D> r = minimise_rotation<D, Free>(f, starts[std::size_t(c)]);
        evaluations += r.evaluations;
        if (r.value < best.value)
            best = r;
    }
    best.evaluations = evaluations;
    return best;
}

/// Minimum and maximum of g(Q) over rotations, searched from the frames `starts_min` (where g
/// takes the values `at_min`) and `starts_max` (values `at_max`).
template <int D, int Free = rotation_parameters<D>, class G>
std::pair<rotation_minimum<D>, rotation_minimum<D>>
min_and_max(G&& g, const std::vector<mat<D, double>>& starts_min, const std::vector<double>& at_min,
            const std::vector<mat<D, double>>& starts_max, std::vector<double> at_max, int refine) {
    rotation_minimum<D> lo = search_from<D, Free>(g, starts_min, at_min, refine);
    for (double& v : at_max)
        v = -v;
    rotation_minimum<D> hi = search_from<D, Free>([&](const mat<D, double>& Q) { return -g(Q); },
                                                  starts_max, at_max, refine);
    hi.value = -hi.value;
    return {lo, hi};
}

/// The same with the values computed here.
template <int D, int Free = rotation_parameters<D>, class G>
std::pair<rotation_minimum<D>, rotation_minimum<D>>
min_and_max(G&& g, const std::vector<mat<D, double>>& starts_min,
            const std::vector<mat<D, double>>& starts_max, int refine) {
    auto values = [&](const std::vector<mat<D, double>>& starts) {
        std::vector<double> v;
        for (const auto& Q : starts)
            v.push_back(g(Q));
        return v;
    };
    return min_and_max<D, Free>(g, starts_min, values(starts_min), starts_max, values(starts_max),
                                refine);
}

template <int D>
directional_extreme<D> extreme_at(double value, const mat<D, double>& Q) {
    directional_extreme<D> e;
    e.value = value;
    e.n = Q.col(0);
    e.m = Q.col(1);
    return e;
}

/// The range of a modulus X = 1 / q from the range [q_lo, q_hi] of its inverse q: bounded when q
/// keeps one sign (unbounded on one side where q reaches 0), otherwise X takes every value beyond
/// 1/q_lo and 1/q_hi (min -inf, max +inf, at the directions of q's extremes).
template <int D>
directional_range<D> inverse_range(const directional_extreme<D>& q_lo,
                                   const directional_extreme<D>& q_hi) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    directional_range<D> r;
    if (q_lo.value >= 0 || q_hi.value <= 0) { // one sign: X from 1/q_hi to 1/q_lo
        r.min = q_hi;
        r.max = q_lo;
        r.min.value = q_hi.value == 0 ? -inf : 1 / q_hi.value;
        r.max.value = q_lo.value == 0 ? inf : 1 / q_lo.value;
    } else {
        r.min = q_lo;
        r.max = q_hi;
        r.min.value = -inf; // approached next to where q crosses 0
        r.max.value = inf;
    }
    return r;
}

} // namespace detail

/// The compliance S = C^-1 (symmetrised) that every directional modulus of the symmetric C
/// needs. Throws std::invalid_argument for a non-finite C and for a singular one (no compliance:
/// the moduli are unbounded); the one check of the library and Python routes.
template <int D>
voigt_matrix<D, double> directional_compliance(const voigt_matrix<D, double>& C) {
    voigt_matrix<D, double> S;
    if (!C.allFinite())
        throw std::invalid_argument("the elastic tensor has a non-finite entry");
    if (!compliance<D, double>(C, S))
        throw std::invalid_argument("the elastic tensor is singular: it has no compliance, and "
                                    "directional moduli are unbounded");
    return (S + S.transpose()) / 2;
}

/// The extremes of E, beta, G and nu of the tensor C over all directions (and, in 3D, all m
/// perpendicular to n). Throws std::invalid_argument when C is singular to working precision (no
/// compliance: the moduli are unbounded).
template <int D>
directional_extremes<D> directional_extremes_of(const voigt_matrix<D, double>& C_in) {
    const voigt_matrix<D, double> C = (C_in + C_in.transpose()) / 2;
    const voigt_matrix<D, double> S = directional_compliance<D>(C);
    directional_extremes<D> out;
    out.positive_definite =
        Eigen::SelfAdjointEigenSolver<voigt_matrix<D, double>>(C, Eigen::EigenvaluesOnly)
            .eigenvalues()[0] > 0;
    constexpr int samples = D == 3 ? 400 : 180;
    constexpr int refine = D == 3 ? 4 : 3;
    const std::vector<vec<D, double>> dirs = direction_samples<D>(samples);
    std::vector<mat<D, double>> frames;
    for (const auto& n : dirs)
        frames.push_back(frame_of<D>(n, perpendicular<D>(n)));

    // beta(n) = n^T B n: exact extremes from the eigenvectors of B.
    {
        const mat<D, double> B =
            voigt_to_strain<D, double>(voigt_vector<D, double>(S * hydrostatic_stress<D>()));
        const Eigen::SelfAdjointEigenSolver<mat<D, double>> eig(B);
        out.beta.min.value = eig.eigenvalues()[0];
        out.beta.min.n = eig.eigenvectors().col(0);
        out.beta.max.value = eig.eigenvalues()[D - 1];
        out.beta.max.n = eig.eigenvectors().col(D - 1);
    }
    // E: extremes of q(n) = a^T S a.
    {
        auto q = [&](const mat<D, double>& Q) {
            const voigt_vector<D, double> a = dyad_stress<D>(Q.col(0), Q.col(0));
            return a.dot(S * a);
        };
        // q depends on n = Q e_1 alone: the spin about n is held.
        const auto [lo, hi] = detail::min_and_max<D, D - 1>(q, frames, frames, refine);
        out.E = detail::inverse_range<D>(detail::extreme_at<D>(lo.value, lo.Q),
                                         detail::extreme_at<D>(hi.value, hi.Q));
        out.E.min.m = out.E.max.m = vec<D, double>::Zero();
    }
    // G and nu. 2D: functions of n alone, m = n turned by 90 degrees. 3D: the frames start at
    // the best m of each sampled n (2 x 2 eigenproblems), for the minimum and for the maximum.
    auto inv_G = [&](const mat<D, double>& Q) {
        const voigt_vector<D, double> b = 2 * dyad_stress<D>(Q.col(0), Q.col(1));
        return b.dot(S * b);
    };
    auto nu = [&](const mat<D, double>& Q) { return poisson_ratio<D>(S, Q.col(0), Q.col(1)); };
    std::vector<mat<D, double>> g_lo = frames, g_hi = frames, nu_lo = frames, nu_hi = frames;
    if constexpr (D == 3) {
        for (std::size_t k = 0; k < dirs.size(); ++k) {
            const vec<3, double>& n = dirs[k];
            const auto [Ag, Bg] = detail::in_plane(detail::inverse_shear_form(S, n), n);
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eg(Ag);
            g_lo[k] = frame_of<3>(n, Bg * eg.eigenvectors().col(0));
            g_hi[k] = frame_of<3>(n, Bg * eg.eigenvectors().col(1));
            const auto [An, Bn] = detail::in_plane(detail::uniaxial_strain<3>(S, n), n);
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> en(An);
            // nu = -m.e.m / (n.e.n): the largest m.e.m gives the smallest nu when n.e.n > 0.
            const bool flip = n.dot(detail::uniaxial_strain<3>(S, n) * n) < 0;
            nu_lo[k] = frame_of<3>(n, Bn * en.eigenvectors().col(flip ? 0 : 1));
            nu_hi[k] = frame_of<3>(n, Bn * en.eigenvectors().col(flip ? 1 : 0));
        }
    }
    {
        const auto [lo, hi] = detail::min_and_max<D>(inv_G, g_lo, g_hi, refine);
        out.G = detail::inverse_range<D>(detail::extreme_at<D>(lo.value, lo.Q),
                                         detail::extreme_at<D>(hi.value, hi.Q));
    }
    {
        const auto [lo, hi] = detail::min_and_max<D>(nu, nu_lo, nu_hi, refine);
        out.nu.min = detail::extreme_at<D>(lo.value, lo.Q);
        out.nu.max = detail::extreme_at<D>(hi.value, hi.Q);
        // Where 1/E changes sign, nu = -m.e.m / (1/E) has poles: every value is taken.
        if (out.E.min.value == -std::numeric_limits<double>::infinity()) {
            out.nu.min.value = -std::numeric_limits<double>::infinity();
            out.nu.max.value = std::numeric_limits<double>::infinity();
        }
    }
    return out;
}

} // namespace granvox
