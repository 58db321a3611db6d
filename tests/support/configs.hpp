/// @file configs.hpp  Dimension x scalar type lists: every property is written once and run in 2D
/// and 3D.
#pragma once

#include <limits>
#include <random>

#include <boost/random/normal_distribution.hpp>

#include "granvox/tensor/voigt.hpp"

namespace granvox::test {

/// One instantiation of a templated test: dimension D and scalar type T.
template <int Dim, class Scalar>
struct config {
    static constexpr int D = Dim;
    using T = Scalar;
};

/// Relative comparison |a - b| <= tol max(|a|, |b|, floor).
template <class T>
bool close(T a, T b, T tol, T floor = T(0)) {
    using std::abs, std::max;
    return abs(a - b) <= tol * max({abs(a), abs(b), floor});
}

/// A random symmetric Voigt matrix with N(0, 1) entries.
template <int D, class T>
voigt_matrix<D, T> random_symmetric(std::mt19937_64& rng) {
    boost::random::normal_distribution<T> normal;
    voigt_matrix<D, T> C;
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = m; n < voigt_size<D>; ++n)
            C(m, n) = C(n, m) = normal(rng);
    return C;
}

/// The shape of a triclinic test cell: the identity with off-diagonal tilts (theta_xy of about
/// 68 degrees); scale it for a cell of another size.
template <int D, class T>
mat<D, T> skewed_shape() {
    mat<D, T> h = mat<D, T>::Identity();
    h(0, 1) = T(0.4);
    if constexpr (D == 3) {
        h(0, 2) = T(-0.3);
        h(1, 2) = T(0.5);
    }
    return h;
}

/// A random rotation (Haar in 2D exactly; random Euler angles in 3D).
template <int D, class T>
mat<D, T> random_rotation(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 6.283185307179586);
    if constexpr (D == 2)
        return rotation_2d<T>(T(u(rng)));
    else
        return rotation_zxz<T>(T(u(rng)), T(u(rng) / 2), T(u(rng)));
}

} // namespace granvox::test

#define GRANVOX_DIMS granvox::test::config<2, double>, granvox::test::config<3, double>
#define GRANVOX_DIMS_SCALARS                                                                       \
    granvox::test::config<2, double>, granvox::test::config<3, double>,                            \
        granvox::test::config<2, long double>, granvox::test::config<3, long double>
