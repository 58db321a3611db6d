/// @file pair_term.test.cpp  The pair term on configurations with a closed-form answer: one pair
/// (energy, forces, Hessian blocks, virial and contact record against the formulas) and a grain
/// overlapping its own periodic image; in 2D and 3D, double and long double.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "granvox/energy/pair_term.hpp"
#include "support/configs.hpp"

using namespace granvox;
using granvox::test::close;

TEST_CASE_TEMPLATE("one harmonic pair: energy, forces, Hessian and virial in closed form", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    const periodic<D, T> box = periodic<D, T>::cube(T(10));
    Eigen::Matrix<T, Eigen::Dynamic, 1> radius(2);
    radius << T(0.5), T(0.7);
    const T sigma = T(1.2), d = T(1.1), delta = T(1) - d / sigma;
    vec<D, T> n = vec<D, T>::Zero();
    n[0] = T(0.6);
    n[1] = T(0.8); // unit vector from grain 0 to grain 1
    Eigen::Matrix<T, D, Eigen::Dynamic> x(D, 2);
    x.col(0) = vec<D, T>::Constant(T(3));
    x.col(1) = x.col(0) + d * n;
    const grain_view<D, T> view{
        Eigen::Map<const Eigen::Matrix<T, D, Eigen::Dynamic>>(x.data(), D, 2), radius, box};
    pair_term<D, T, harmonic> term;

    CHECK(close(term.energy(view), delta * delta / T(2), T(1e-15)));
    Eigen::Matrix<T, D, Eigen::Dynamic> g = Eigen::Matrix<T, D, Eigen::Dynamic>::Zero(D, 2);
    CHECK(close(term.energy_gradient(view, g), delta * delta / T(2), T(1e-15)));
    // dU/dx_1 = U'(r) n = -(delta / sigma) n, and the opposite on grain 0
    const vec<D, T> g1 = -(delta / sigma) * n;
    CHECK((g.col(1) - g1).norm() <= T(1e-15));
    CHECK((g.col(0) + g1).norm() <= T(1e-15));

    // d2U/dr dr = U'' n n^T + U'/r (I - n n^T), U'' = 1/sigma^2, U' = -delta/sigma
    const mat<D, T> K = n * n.transpose() / (sigma * sigma) -
                        (delta / sigma / d) * (mat<D, T>::Identity() - n * n.transpose());
    std::vector<Eigen::Triplet<T>> t;
    term.add_hessian(view, t);
    Eigen::SparseMatrix<T> hs(2 * D, 2 * D);
    hs.setFromTriplets(t.begin(), t.end());
    const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> h(hs);
    CHECK((h.block(0, 0, D, D) - K).cwiseAbs().maxCoeff() <= T(1e-14));
    CHECK((h.block(D, D, D, D) - K).cwiseAbs().maxCoeff() <= T(1e-14));
    CHECK((h.block(0, D, D, D) + K).cwiseAbs().maxCoeff() <= T(1e-14));
    CHECK((h.block(D, 0, D, D) + K).cwiseAbs().maxCoeff() <= T(1e-14));

    // virial sum over pairs of f r^T with f = -U'(r) n: (delta / sigma) d n n^T
    mat<D, T> w = mat<D, T>::Zero();
    term.add_virial(view, w);
    CHECK((w - (delta / sigma) * d * n * n.transpose()).cwiseAbs().maxCoeff() <= T(1e-15));

    const auto c = term.contacts(view);
    REQUIRE(c.size() == 1);
    CHECK(c[0].i == 0);
    CHECK(c[0].j == 1);
    CHECK(c[0].image == Eigen::Matrix<int, D, 1>::Zero());
    CHECK(close(c[0].overlap, delta, T(1e-14)));
    CHECK((c[0].r - d * n).norm() <= T(1e-14));

    // apart: nothing
    x.col(1) = x.col(0) + T(1.3) * n;
    CHECK(term.energy(view) == T(0));
    CHECK(term.contacts(view).empty());
}

TEST_CASE_TEMPLATE("a grain overlapping its own image along each axis", C, GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    // One grain of diameter 1 in a cube of side 0.9: it overlaps its images at +-L e_a, delta =
    // 1 - 0.9 = 0.1, each pair once (D pairs), and the forces cancel.
    const periodic<D, T> box = periodic<D, T>::cube(T(0.9));
    Eigen::Matrix<T, Eigen::Dynamic, 1> radius(1);
    radius << T(0.5);
    Eigen::Matrix<T, D, Eigen::Dynamic> x =
        Eigen::Matrix<T, D, Eigen::Dynamic>::Constant(D, 1, T(0.2));
    const grain_view<D, T> view{
        Eigen::Map<const Eigen::Matrix<T, D, Eigen::Dynamic>>(x.data(), D, 1), radius, box};
    pair_term<D, T, harmonic> term(harmonic{}, T(0.3), neighbour_method::brute_force);
    const T delta = T(1) - T(0.9);
    CHECK(close(term.energy(view), T(D) * delta * delta / T(2), T(1e-13)));
    const auto c = term.contacts(view);
    CHECK(c.size() == std::size_t(D));
    for (const auto& k : c) {
        CHECK(k.i == 0);
        CHECK(k.j == 0);
        CHECK(k.image.cwiseAbs().sum() == 1);
    }
    Eigen::Matrix<T, D, Eigen::Dynamic> g = Eigen::Matrix<T, D, Eigen::Dynamic>::Zero(D, 1);
    term.energy_gradient(view, g);
    CHECK(g.norm() <= T(1e-15));
}
