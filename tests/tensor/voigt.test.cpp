/// @file voigt.test.cpp  Voigt tables, conversions, elementary strains, rotations, compliance.
#include <doctest/doctest.h>

#include "granvox/tensor/voigt.hpp"
#include "support/configs.hpp"

using namespace granvox;
using granvox::test::close;

TEST_CASE("voigt order is xx yy zz yz xz xy in 3D and xx yy xy in 2D") {
    constexpr std::array<std::array<int, 2>, 6> order3{
        {{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}}};
    constexpr std::array<std::array<int, 2>, 3> order2{{{0, 0}, {1, 1}, {0, 1}}};
    static_assert(voigt<3>.pair == order3);
    static_assert(voigt<2>.pair == order2);
    static_assert(voigt_size<2> == 3 && voigt_size<3> == 6);
    static_assert(independent_constants<2> == 6 && independent_constants<3> == 21);
}

TEST_CASE_TEMPLATE("voigt tables are mutually inverse", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // A triclinic solid has one constant per entry of the symmetric Voigt matrix.
    static_assert(independent_constants<D> == voigt_size<D> * (voigt_size<D> + 1) / 2);
    for (int m = 0; m < voigt_size<D>; ++m) {
        const auto [i, j] = voigt<D>.pair[m];
        CHECK(i <= j);
        CHECK(voigt<D>.index[i][j] == m);
        CHECK(voigt<D>.index[j][i] == m);
        CHECK(is_shear<D>(m) == (i != j));
    }
}

TEST_CASE_TEMPLATE("strain and stress conversions round trip with engineering shears", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    std::mt19937_64 rng(7);
    const mat<D, T> a = mat<D, T>::Random();
    const mat<D, T> e = (a + a.transpose()) / T(2);
    const voigt_vector<D, T> ev = strain_to_voigt<D, T>(e);
    CHECK((voigt_to_strain<D, T>(ev) - e).norm() <= 10 * std::numeric_limits<T>::epsilon());
    CHECK(ev[voigt<D>.index[0][1]] == T(2) * e(0, 1));
    CHECK((voigt_to_stress<D, T>(stress_to_voigt<D, T>(e)) - e).norm() <=
          10 * std::numeric_limits<T>::epsilon());

    // sigma_ij = C_ijkl e_kl and e:C:e agree with the Voigt products sigma = C e, e^T C e.
    const voigt_matrix<D, T> Cm = test::random_symmetric<D, T>(rng);
    const voigt_vector<D, T> sv = Cm * ev;
    T energy = 0;
    for (int i = 0; i < D; ++i)
        for (int j = 0; j < D; ++j) {
            T sij = 0;
            for (int k = 0; k < D; ++k)
                for (int l = 0; l < D; ++l)
                    sij += tensor_component<D, T>(Cm, i, j, k, l) * e(k, l);
            CHECK(close<T>(sij, sv[voigt<D>.index[i][j]], T(1e-13), T(1)));
            energy += sij * e(i, j);
        }
    CHECK(close<T>(energy, ev.dot(Cm * ev), T(1e-13), T(1)));
}

TEST_CASE_TEMPLATE("elementary strains have the paper's signs", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const double g = 1e-3;
    for (int m = 0; m < voigt_size<D>; ++m) {
        const mat<D, double> G = elementary_strain<D, double>(m, g);
        const voigt_vector<D, double> v = strain_to_voigt<D, double>((G + G.transpose()) / 2.0);
        voigt_vector<D, double> expected = voigt_vector<D, double>::Zero();
        expected[m] = elementary_strain_sign<D>(m) * g;
        CHECK((v - expected).norm() <= 1e-18);
        // Gamma_m is upper triangular: r -> r (Gamma + I) for row vectors.
        CHECK(G.template triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm() == 0.0);
        CHECK(std::abs(G.sum() - (is_shear<D>(m) ? g : -g)) <= 1e-15 * g);
    }
}

TEST_CASE_TEMPLATE("rotation by the Bond matrix equals the explicit four-index rotation", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 5; ++trial) {
        const voigt_matrix<D, T> Cm = test::random_symmetric<D, T>(rng);
        const mat<D, T> Q = test::random_rotation<D, T>(rng);
        CHECK((Q * Q.transpose() - mat<D, T>::Identity()).norm() <= T(1e-14));
        CHECK(close<T>(Q.determinant(), T(1), T(1e-14)));
        const voigt_matrix<D, T> R = rotate<D, T>(Cm, Q);
        for (int m = 0; m < voigt_size<D>; ++m)
            for (int n = 0; n < voigt_size<D>; ++n) {
                const auto [i, j] = voigt<D>.pair[m];
                const auto [k, l] = voigt<D>.pair[n];
                T s = 0;
                for (int p = 0; p < D; ++p)
                    for (int q = 0; q < D; ++q)
                        for (int r = 0; r < D; ++r)
                            for (int t = 0; t < D; ++t)
                                s += Q(i, p) * Q(j, q) * Q(k, r) * Q(l, t) *
                                     tensor_component<D, T>(Cm, p, q, r, t);
                CHECK(close<T>(R(m, n), s, T(1e-13), T(1)));
            }
        // Rotating back restores C; the stress Bond matrix maps rotated stresses.
        CHECK((rotate<D, T>(R, mat<D, T>(Q.transpose())) - Cm).norm() <= T(1e-13));
        const mat<D, T> a = mat<D, T>::Random();
        const mat<D, T> s = a + a.transpose();
        CHECK((stress_to_voigt<D, T>(mat<D, T>(Q * s * Q.transpose())) -
               bond_matrix<D, T>(Q) * stress_to_voigt<D, T>(s))
                  .norm() <= T(1e-13));
    }
}

TEST_CASE("ZXZ Euler angles compose z, x, z rotations") {
    const double t = 0.3, p = 1.1, s = -0.7;
    const mat<3, double> Q = rotation_zxz(t, p, s);
    const Eigen::Matrix3d ref = (Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(p, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(s, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
    CHECK((Q - ref).norm() <= 1e-15);
    CHECK((rotation_2d(0.4) - Eigen::Rotation2Dd(0.4).toRotationMatrix()).norm() <= 1e-16);
}

TEST_CASE_TEMPLATE("compliance is the inverse and singular tensors are reported", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    std::mt19937_64 rng(3);
    const voigt_matrix<D, T> Cm = test::random_symmetric<D, T>(rng);
    voigt_matrix<D, T> S;
    REQUIRE(compliance<D, T>(Cm, S));
    CHECK((Cm * S - voigt_matrix<D, T>::Identity()).norm() <= T(1e-12));
    voigt_matrix<D, T> sing = Cm;
    sing.row(0).setZero();
    sing.col(0).setZero();
    CHECK_FALSE(compliance<D, T>(sing, S));
}
