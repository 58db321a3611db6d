/// @file waves.hpp  Plane elastic waves: the Christoffel equation, phase and group velocities
/// along a direction, and the extremes of each mode's speed over directions
/// (docs/ANISOTROPY.md, "Wave speeds"), for D = 2 and 3.
///
/// A plane wave u = p exp(i (k n.x - w t)) in a medium of mass density rho with moduli C_ijkl
/// solves the Christoffel equation Gamma(n) p = rho v^2 p, Gamma_ik = C_ijkl n_j n_l, v = w / k.
/// Its D eigenvalues rho v^2 ("wave moduli") give the modes, sorted fastest first: the
/// quasi-longitudinal wave P and the quasi-shear waves S1 (fast) and S2 (slow; 3D only). The
/// group (energy) velocity of a mode with unit polarisation p is
///   v_g,j = C_ijkl p_i p_k n_l / (rho v)          (the gradient of w(k) = sqrt(p.Gamma(k).p /
///   rho)).
/// A tensor that is not positive definite has directions where a wave modulus is <= 0: there the
/// speed is NaN (no propagating wave) and the modulus is still reported.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/parameter_error.hpp"
#include "granvox/tensor/directional.hpp"
#include "granvox/tensor/rotation_search.hpp"
#include "granvox/tensor/voigt.hpp"

namespace granvox {

/// The Christoffel matrix Gamma_ik = C_ijkl n_j n_l (symmetric for symmetric C).
template <int D>
mat<D, double> christoffel(const voigt_matrix<D, double>& C, const vec<D, double>& n) {
    mat<D, double> G = mat<D, double>::Zero();
    for (int i = 0; i < D; ++i)
        for (int k = 0; k < D; ++k)
            for (int j = 0; j < D; ++j)
                for (int l = 0; l < D; ++l)
                    G(i, k) += C(voigt<D>.index[i][j], voigt<D>.index[k][l]) * n[j] * n[l];
    return G;
}

/// One mode of a plane wave along a direction.
template <int D>
struct wave_mode {
    double modulus;                ///< rho v^2, an eigenvalue of Gamma(n)
    double speed;                  ///< v = sqrt(modulus / rho); NaN where modulus <= 0
    vec<D, double> polarisation;   ///< unit eigenvector p of Gamma(n)
    vec<D, double> group_velocity; ///< C_ijkl p_i p_k n_l / (rho v); NaN where the speed is
};

/// The D modes along the direction n (normalised here), fastest first (P, S1, S2), for mass
/// density rho. Throws parameter_error for rho not positive and finite, std::invalid_argument for
/// a zero or non-finite n or a non-finite C.
template <int D>
std::array<wave_mode<D>, D> wave_modes(const voigt_matrix<D, double>& C, const vec<D, double>& n_in,
                                       double rho) {
    require_positive("density", rho);
    if (!C.allFinite())
        throw std::invalid_argument("the elastic tensor has a non-finite entry");
    if (!(n_in.norm() > 0) || !n_in.allFinite())
        throw std::invalid_argument("a wave direction is zero or not finite");
    const vec<D, double> n = n_in.normalized();
    const voigt_matrix<D, double> Cs = (C + C.transpose()) / 2;
    const Eigen::SelfAdjointEigenSolver<mat<D, double>> eig(christoffel<D>(Cs, n));
    std::array<wave_mode<D>, D> out;
    for (int k = 0; k < D; ++k) {
        wave_mode<D>& w = out[std::size_t(k)];
        w.modulus = eig.eigenvalues()[D - 1 - k];
        w.polarisation = eig.eigenvectors().col(D - 1 - k);
        w.speed =
            w.modulus > 0 ? std::sqrt(w.modulus / rho) : std::numeric_limits<double>::quiet_NaN();
        // v_g,j = p_i C_ijkl p_k n_l / (rho v)
        vec<D, double> g = vec<D, double>::Zero();
        for (int i = 0; i < D; ++i)
            for (int j = 0; j < D; ++j)
                for (int k2 = 0; k2 < D; ++k2)
                    for (int l = 0; l < D; ++l)
                        g[j] += Cs(voigt<D>.index[i][j], voigt<D>.index[k2][l]) *
                                w.polarisation[i] * w.polarisation[k2] * n[l];
        w.group_velocity = g / (rho * w.speed);
    }
    return out;
}

/// The slowest and fastest value over directions of each mode's wave modulus and speed.
template <int D>
struct wave_extremes {
    /// Per mode (P, S1, S2): the range of rho v^2 over directions, with the directions (n) and the
    /// polarisation there (m).
    std::array<directional_range<D>, D> modulus;
    /// Per mode: the range of v (NaN where the modulus range reaches <= 0).
    std::array<std::array<double, 2>, D> speed;
    double density = 1;
};

/// The extremes over directions of each mode of the tensor C at mass density rho (> 0, finite).
/// Sampled on 400 directions (3D; 180 in 2D) and refined by a Newton search; where two modes
/// touch (acoustic axes) a mode's speed is not smooth and its extreme may sit there: the search
/// then keeps the best sample it improved on.
template <int D>
wave_extremes<D> wave_extremes_of(const voigt_matrix<D, double>& C_in, double rho) {
    require_positive("density", rho);
    if (!C_in.allFinite())
        throw std::invalid_argument("the elastic tensor has a non-finite entry");
    const voigt_matrix<D, double> C = (C_in + C_in.transpose()) / 2;
    constexpr int samples = D == 3 ? 400 : 180;
    constexpr int refine = D == 3 ? 3 : 2;
    std::vector<mat<D, double>> frames;
    for (const auto& n : direction_samples<D>(samples))
        frames.push_back(frame_of<D>(n, perpendicular<D>(n)));
    wave_extremes<D> out;
    out.density = rho;
    // The eigenvalues of Gamma(n), ascending, by the closed-form solver (2 x 2, 3 x 3): the
    // samples are computed once for all modes.
    auto moduli = [&](const mat<D, double>& Q) {
        Eigen::SelfAdjointEigenSolver<mat<D, double>> eig;
        eig.computeDirect(christoffel<D>(C, vec<D, double>(Q.col(0))), Eigen::EigenvaluesOnly);
        return vec<D, double>(eig.eigenvalues());
    };
    std::vector<vec<D, double>> sampled;
    for (const auto& Q : frames)
        sampled.push_back(moduli(Q));
    for (int k = 0; k < D; ++k) {
        auto modulus = [&](const mat<D, double>& Q) { return moduli(Q)[D - 1 - k]; };
        std::vector<double> values;
        for (const auto& v : sampled)
            values.push_back(v[D - 1 - k]);
        const auto [lo, hi] =
            detail::min_and_max<D, D - 1>(modulus, frames, values, frames, values, refine);
        auto at = [&](const rotation_minimum<D>& r) {
            directional_extreme<D> e;
            e.value = r.value;
            e.n = r.Q.col(0);
            e.m = wave_modes<D>(C, e.n, rho)[std::size_t(k)].polarisation;
            return e;
        };
        out.modulus[std::size_t(k)].min = at(lo);
        out.modulus[std::size_t(k)].max = at(hi);
        const double nan = std::numeric_limits<double>::quiet_NaN();
        out.speed[std::size_t(k)] = {lo.value > 0 ? std::sqrt(lo.value / rho) : nan,
                                     hi.value > 0 ? std::sqrt(hi.value / rho) : nan};
    }
    return out;
}

} // namespace granvox
