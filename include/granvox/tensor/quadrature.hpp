/// @file quadrature.hpp  Exact orientation quadrature of the probe response R(Q): an independent
/// route to the closed forms of anisotropy.hpp that rotates C itself.
///
/// R(Q) is a polynomial of degree 4 in the entries of Q, so R^2 has degree 8. 2D: the uniform
/// rule with 9 angles integrates trigonometric polynomials of degree 8 exactly. 3D, ZXZ Euler
/// angles with the Haar measure sin(phi) dtheta dphi dpsi / 8 pi^2: uniform 9-point rules in theta
/// and psi project onto the Wigner components D^l_00, which are Legendre polynomials of degree
/// <= 8 in cos(phi), integrated exactly by 5-point Gauss-Legendre. Hence 405 nodes in 3D.
#pragma once

#include <numbers>
#include <vector>

#include <boost/math/quadrature/gauss.hpp>

#include "granvox/tensor/anisotropy.hpp"

namespace granvox {

/// A quadrature rule on SO(D): rotations and weights summing to 1.
template <int D, class T>
struct orientation_rule {
    std::vector<mat<D, T>> rotations;
    std::vector<T> weights;
};

/// The product rule: `n_uniform` angles per uniform axis (>= 9 for exactness at degree 8) and,
/// in 3D, a 5-point Gauss-Legendre rule in cos(phi) (exact for Legendre degree <= 9).
template <int D, class T>
orientation_rule<D, T> haar_rule(int n_uniform = 9) {
    orientation_rule<D, T> rule;
    const T two_pi = T(2) * std::numbers::pi_v<T>;
    if constexpr (D == 2) {
        for (int a = 0; a < n_uniform; ++a) {
            rule.rotations.push_back(rotation_2d<T>(two_pi * T(a) / T(n_uniform)));
            rule.weights.push_back(T(1) / T(n_uniform));
        }
    } else {
        using gl = boost::math::quadrature::gauss<T, 5>;
        std::vector<T> u, w; // nodes in cos(phi) on [-1, 1], weights summing to 2
        for (std::size_t k = 0; k < gl::abscissa().size(); ++k) {
            const T x = gl::abscissa()[k];
            u.push_back(x);
            w.push_back(gl::weights()[k]);
            if (x != T(0)) {
                u.push_back(-x);
                w.push_back(gl::weights()[k]);
            }
        }
        for (int a = 0; a < n_uniform; ++a)
            for (std::size_t k = 0; k < u.size(); ++k)
                for (int b = 0; b < n_uniform; ++b) {
                    using std::acos;
                    rule.rotations.push_back(rotation_zxz<T>(
                        two_pi * T(a) / T(n_uniform), acos(u[k]), two_pi * T(b) / T(n_uniform)));
                    rule.weights.push_back(w[k] / T(2 * n_uniform * n_uniform));
                }
    }
    return rule;
}

/// Mean and standard deviation of R(Q) = e_v^T (M(Q) C M(Q)^T) e_v by quadrature, where e_v is
/// the Voigt (engineering) form of the probe strain e and C is rotated explicitly.
template <int D, class T>
orientation_stats<T> quadrature_average(const voigt_matrix<D, T>& C, const mat<D, T>& e,
                                        const orientation_rule<D, T>& rule) {
    const voigt_vector<D, T> ev = strain_to_voigt<D, T>(e);
    std::vector<T> r(rule.rotations.size());
    T mean = 0;
    for (std::size_t q = 0; q < r.size(); ++q) {
        r[q] = ev.dot(rotate<D, T>(C, rule.rotations[q]) * ev);
        mean += rule.weights[q] * r[q];
    }
    T var = 0;
    for (std::size_t q = 0; q < r.size(); ++q)
        var += rule.weights[q] * (r[q] - mean) * (r[q] - mean);
    using std::sqrt;
    return {mean, sqrt(var)};
}

/// All anisotropy measures by quadrature (the reference route of the tests and benchmarks).
template <int D, class T>
anisotropy_measures<T> anisotropy_by_quadrature(const voigt_matrix<D, T>& C, convention conv,
                                                const orientation_rule<D, T>& rule) {
    using std::sqrt;
    const T s = conv == convention::paper ? T(1) : T(0.5);
    const auto g = quadrature_average<D, T>(C, detail::shear_probe<D, T>(s), rule);
    const auto u = quadrature_average<D, T>(C, detail::uniaxial_probe<D, T>(), rule);
    const auto b = quadrature_average<D, T>(C, mat<D, T>(-mat<D, T>::Identity() / T(D)), rule);
    anisotropy_measures<T> r{};
    r.G_DC = g.mean;
    r.G_AC = g.stdev;
    r.U_DC = u.mean;
    r.U_AC = u.stdev;
    r.B_DC = b.mean;
    set_ratios(r);
    return r;
}

} // namespace granvox
