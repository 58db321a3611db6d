/// @file factorisation.test.cpp  The factorisations behind linear response, on matrices whose
/// answer is known: a 1D Laplacian with a spring to ground (SPD, known inverse action), an
/// indefinite matrix (negative pivots) and the product of the pivots (the determinant).
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "granvox/linalg/factorisation.hpp"

using namespace granvox::linalg;

namespace {

/// Lower triangle of the n x n matrix tridiag(-1, 2 + shift, -1).
template <class T>
Eigen::SparseMatrix<T> laplacian_lower(int n, T shift) {
    std::vector<Eigen::Triplet<T>> t;
    for (int i = 0; i < n; ++i) {
        t.emplace_back(i, i, T(2) + shift);
        if (i + 1 < n)
            t.emplace_back(i + 1, i, T(-1));
    }
    Eigen::SparseMatrix<T> a(n, n);
    a.setFromTriplets(t.begin(), t.end());
    return a;
}

/// The full symmetric matrix of a lower triangle.
template <class T>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> full(const Eigen::SparseMatrix<T>& lower) {
    const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> l(lower);
    Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> a = l + l.transpose();
    a.diagonal() /= T(2);
    return a;
}

/// Solves, checks the residual and the determinant (product of the pivots), and counts the
/// negative pivots.
template <class Factor, class T>
int check_factor(const Eigen::SparseMatrix<T>& lower, T det) {
    Factor f;
    REQUIRE(f.compute(lower));
    const auto a = full(lower);
    Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> b(a.rows(), 3);
    for (Eigen::Index i = 0; i < b.rows(); ++i)
        for (int c = 0; c < 3; ++c)
            b(i, c) = T(std::sin(double(i + 1) * (c + 1)));
    const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> x = f.solve(b);
    CHECK((a * x - b).norm() <= T(1e-12) * b.norm());
    const auto d = f.pivots();
    CHECK(std::abs(double(d.prod() / det) - 1) <= 1e-11);
    int negative = 0;
    for (Eigen::Index i = 0; i < d.size(); ++i)
        negative += d[i] < 0;
    return negative;
}

} // namespace

TEST_CASE_TEMPLATE("simplicial LDL^T: solves, pivots and the determinant", T, double, long double) {
    // det tridiag(-1, 2, -1) of size n is n + 1.
    const int n = 40;
    CHECK(check_factor<simplicial_factor<T>, T>(laplacian_lower<T>(n, T(0)), T(n + 1)) == 0);
    // Shift -1/2: eigenvalues 3/2 - 2 cos(k pi / (n + 1)), k = 1 .. n, 9 of them negative, and
    // no pivot of the LDL^T exactly zero (a shift of -1 gives the pivots 1, 0, ...).
    const auto indefinite = laplacian_lower<T>(n, T(-0.5));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>> eig(
        full(indefinite));
    int expected = 0;
    for (Eigen::Index i = 0; i < n; ++i)
        expected += eig.eigenvalues()[i] < 0;
    REQUIRE(expected > 5);
    const T det = eig.eigenvalues().prod();
    // Sylvester's law of inertia: LDL^T has as many negative pivots as negative eigenvalues.
    CHECK(check_factor<simplicial_factor<T>, T>(indefinite, det) == expected);
    CHECK(simplicial_factor<T>::name() == "simplicial");
}

TEST_CASE("supernodal LL^T where CHOLMOD is built: the same solves; refuses indefinite matrices") {
#if defined(GRANVOX_HAVE_CHOLMOD)
    static_assert(have_supernodal<double> && !have_supernodal<long double>);
    const int n = 200;
    CHECK(check_factor<supernodal_factor, double>(laplacian_lower<double>(n, 0.0), double(n + 1)) ==
          0);
    supernodal_factor f;
    CHECK_FALSE(f.compute(laplacian_lower<double>(n, -0.5)));
    CHECK(supernodal_factor::name() == "supernodal");
#else
    static_assert(!have_supernodal<double>);
    MESSAGE("built without CHOLMOD: only the simplicial factorisation exists");
    CHECK_FALSE(have_supernodal<double>);
#endif
}

TEST_CASE("factorisation names parse back; unknown names are refused") {
    for (const auto f :
         {factorisation::automatic, factorisation::simplicial, factorisation::supernodal})
        CHECK(parse_factorisation(to_string(f)) == f);
    CHECK_THROWS_AS(parse_factorisation("dense"), std::invalid_argument);
}
