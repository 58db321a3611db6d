/// @file anisotropy.test.cpp  Closed-form anisotropy measures against an exact orientation
/// quadrature, isotropic and cubic limits, rotation invariance, conventions, Voigt/Reuss.
#include <algorithm>
#include <cmath>
#include <random>

#include <doctest/doctest.h>

#include "granvox/tensor/anisotropy.hpp"
#include "granvox/tensor/quadrature.hpp"
#include "granvox/tensor/random.hpp"
#include "support/configs.hpp"

using namespace granvox;
using granvox::test::close;

namespace {

template <int D, class T>
void check_measures_close(const anisotropy_measures<T>& a, const anisotropy_measures<T>& b, T tol,
                          T scale) {
    CHECK(close<T>(a.G_DC, b.G_DC, tol, scale));
    CHECK(close<T>(a.G_AC, b.G_AC, tol, scale));
    CHECK(close<T>(a.B_DC, b.B_DC, tol, scale));
    CHECK(close<T>(a.U_DC, b.U_DC, tol, scale));
    CHECK(close<T>(a.U_AC, b.U_AC, tol, scale));
    CHECK(a.A_G_defined == b.A_G_defined);
    if (a.A_G_defined)
        CHECK(close<T>(a.A_G, b.A_G, T(10) * tol));
    CHECK(a.A_C_defined == b.A_C_defined);
    if (a.A_C_defined)
        CHECK(close<T>(a.A_C, b.A_C, T(10) * tol));
}

} // namespace

TEST_CASE_TEMPLATE("closed forms equal the exact orientation quadrature", C, GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    std::mt19937_64 rng(2024);
    const auto rule = haar_rule<D, T>();
    const auto finer = haar_rule<D, T>(13); // an exact rule stays exact with more nodes
    for (int trial = 0; trial < 20; ++trial) {
        voigt_matrix<D, T> Cm = test::random_symmetric<D, T>(rng);
        if (trial % 2)
            Cm += T(5) * voigt_matrix<D, T>::Identity(); // also positive-definite tensors
        const T scale = Cm.norm();
        for (const convention conv : {convention::engineering, convention::paper}) {
            const auto closed = anisotropy<D, T>(Cm, conv);
            check_measures_close<D, T>(closed, anisotropy_by_quadrature<D, T>(Cm, conv, rule),
                                       T(1e-12), scale);
            if (trial < 3)
                check_measures_close<D, T>(closed, anisotropy_by_quadrature<D, T>(Cm, conv, finer),
                                           T(1e-12), scale);
        }
    }
}

TEST_CASE_TEMPLATE("any probe strain: closed form equals quadrature", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    std::mt19937_64 rng(99);
    const auto rule = haar_rule<D, T>();
    for (int trial = 0; trial < 10; ++trial) {
        const voigt_matrix<D, T> Cm = test::random_symmetric<D, T>(rng);
        const mat<D, T> a = mat<D, T>::Random();
        const mat<D, T> e = a + a.transpose();
        const auto s1 = orientation_average<D, T>(Cm, e);
        const auto s2 = quadrature_average<D, T>(Cm, e, rule);
        CHECK(close<T>(s1.mean, s2.mean, T(1e-12), Cm.norm() * e.squaredNorm()));
        CHECK(close<T>(s1.stdev, s2.stdev, T(1e-12), Cm.norm() * e.squaredNorm()));
    }
}

TEST_CASE_TEMPLATE("a small fourth-order part keeps its relative accuracy", C, GRANVOX_DIMS) {
    // C = isotropic + a second-order part + t H with H fully traceless (the cubic harmonic):
    // |C_4|^2 must be t^2 |H|^2 to round-off relative to t^2, not to |C - C_iso|^2 (a
    // difference of squared norms was wrong by 100 % at t = 1e-8 in 2D).
    constexpr int D = C::D;
    using T = typename C::T;
    auto tensor = [](auto&& f) {
        voigt_matrix<D, T> m;
        for (int a = 0; a < voigt_size<D>; ++a)
            for (int b = 0; b < voigt_size<D>; ++b)
                m(a, b) = f(voigt<D>.pair[a][0], voigt<D>.pair[a][1], voigt<D>.pair[b][0],
                            voigt<D>.pair[b][1]);
        return m;
    };
    auto delta = [](int i, int j) { return T(i == j); };
    mat<D, T> h = mat<D, T>::Zero(); // a deviator
    h(0, 0) = T(0.4);
    h(1, 1) = T(-0.4);
    h(0, 1) = h(1, 0) = T(0.25);
    const voigt_matrix<D, T> base = tensor([&](int i, int j, int k, int l) {
        return T(1.3) * delta(i, j) * delta(k, l) +
               T(0.7) * (delta(i, k) * delta(j, l) + delta(i, l) * delta(j, k)) +
               delta(i, j) * h(k, l) + h(i, j) * delta(k, l);
    });
    // H_ijkl = sum_a e_a e_a e_a e_a - (d_ij d_kl + d_ik d_jl + d_il d_jk) / (D + 2): traceless
    const voigt_matrix<D, T> H = tensor([&](int i, int j, int k, int l) {
        const T cube = T(i == j && j == k && k == l);
        const T iso =
            delta(i, j) * delta(k, l) + delta(i, k) * delta(j, l) + delta(i, l) * delta(j, k);
        return cube - iso / T(D + 2);
    });
    T H2 = 0;
    for (int a = 0; a < voigt_size<D>; ++a)
        for (int b = 0; b < voigt_size<D>; ++b)
            H2 += T(multiplicity<D>(a) * multiplicity<D>(b)) * H(a, b) * H(a, b);
    CHECK(detail::decompose<D, T>(H).norm2_4 == doctest::Approx(double(H2)).epsilon(1e-14));
    for (const T t : {T(1), T(1e-4), T(1e-8)}) {
        const voigt_matrix<D, T> Ct = base + t * H;
        const auto parts = detail::decompose<D, T>(Ct);
        CHECK(parts.norm2_4 / (t * t * H2) == doctest::Approx(1.0).epsilon(1e-7));
        if constexpr (D == 2) { // the 2D shear probe sees C_4 alone: G_AC is linear in t
            const T g1 = anisotropy<D, T>(base + H).G_AC;
            CHECK(anisotropy<D, T>(Ct).G_AC / (t * g1) == doctest::Approx(1.0).epsilon(1e-7));
        }
    }
}

TEST_CASE_TEMPLATE("an isotropic tensor gives zero anisotropy", C, GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    // Exactly isotropic in floating point (C11 == C12 + 2 C44 exactly): exactly zero.
    for (const auto& [lambda, mu] :
         {std::pair<T, T>{T(1), T(2)}, {T(-0.375), T(1.25)}, {T(3.5), T(0.0078125)}}) {
        const voigt_matrix<D, T> Cm = isotropic_tensor<D, T>(lambda, mu);
        for (const convention conv : {convention::engineering, convention::paper}) {
            const auto a = anisotropy<D, T>(Cm, conv);
            CHECK(a.G_AC == T(0));
            CHECK(a.U_AC == T(0));
            CHECK(a.A_G == T(0));
            CHECK(a.A_C == T(0));
            const T g = conv == convention::paper ? T(4) * mu : mu;
            CHECK(close<T>(a.G_DC, g, T(1e-15)));
            CHECK(close<T>(a.U_DC, lambda + T(2) * mu, T(1e-15)));
            CHECK(close<T>(a.B_DC, lambda + T(2) * mu / T(D), T(1e-15)));
        }
        const auto vr = voigt_reuss_averages<D, T>(Cm);
        CHECK(vr.defined);
        CHECK(close<T>(vr.G_V, mu, T(1e-15)));
        CHECK(close<T>(vr.G_R, mu, T(1e-14)));
        CHECK(close<T>(vr.K_R, vr.K_V, T(1e-14)));
        using std::abs;
        CHECK(abs(vr.A_U) <= T(1e-13));
    }
    // Isotropic up to rounding of its entries: anisotropy at the level of the rounding.
    const voigt_matrix<D, T> Cr = isotropic_tensor<D, T>(T(1.3), T(0.7));
    const auto a = anisotropy<D, T>(Cr);
    CHECK(a.A_G <= T(8) * std::numeric_limits<T>::epsilon());
    CHECK(a.A_C <= T(8) * std::numeric_limits<T>::epsilon());
}

TEST_CASE_TEMPLATE("measures are invariant under rotation of C", C, GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    std::mt19937_64 rng(5);
    int defined = 0;
    for (int trial = 0; trial < 10; ++trial) {
        const voigt_matrix<D, T> Cm =
            test::random_symmetric<D, T>(rng) + T(4) * voigt_matrix<D, T>::Identity();
        const voigt_matrix<D, T> R = rotate<D, T>(Cm, test::random_rotation<D, T>(rng));
        const auto a = anisotropy<D, T>(Cm), b = anisotropy<D, T>(R);
        check_measures_close<D, T>(a, b, T(1e-12), Cm.norm());
        const auto va = voigt_reuss_averages<D, T>(Cm), vb = voigt_reuss_averages<D, T>(R);
        CHECK(va.defined == vb.defined);
        if (va.defined) {
            CHECK(close<T>(va.A_U, vb.A_U, T(1e-11), T(1)));
            ++defined;
        }
        CHECK(close<T>(va.G_R, vb.G_R, T(1e-11)));
        CHECK(close<T>(va.K_R, vb.K_R, T(1e-11)));
    }
    CHECK(defined >= 3); // A^U compared on enough of them
}

TEST_CASE_TEMPLATE("cubic (2D square) tensors match their own closed forms", C,
                   GRANVOX_DIMS_SCALARS) {
    // With Delta = C11 - C12 - 2 C44, the rotated moduli are C'_1212 = C44 + Delta sum_p
    // a_p^2 b_p^2 and C'_1111 = C11 - Delta (1 - sum_p a_p^4) for the rotated axes a, b.
    // Moments of uniform directions: 3D <sum a^4> = 3/5, var 16/525, <sum a^2 b^2> = 1/5,
    // var 3/175; 2D <cos^4 + sin^4> = 3/4, both variances 1/32.
    constexpr int D = C::D;
    using T = typename C::T;
    using std::sqrt, std::abs;
    for (const auto& [c11, c12, c44] : {std::array<T, 3>{T(2.3), T(1.1), T(0.4)},
                                        {T(1.0), T(0.2), T(1.7)},
                                        {T(5.0), T(-1.0), T(0.3)}}) {
        const voigt_matrix<D, T> Cm = cubic_tensor<D, T>(c11, c12, c44);
        const T delta = c11 - c12 - T(2) * c44;
        const T mean_a4 = D == 3 ? T(3) / T(5) : T(3) / T(4);
        const T var_a4 = D == 3 ? T(16) / T(525) : T(1) / T(32);
        const T mean_ab = D == 3 ? T(1) / T(5) : T(1) / T(4);
        const T var_ab = D == 3 ? T(3) / T(175) : T(1) / T(32);
        const auto a = anisotropy<D, T>(Cm);
        CHECK(close<T>(a.G_DC, c44 + delta * mean_ab, T(1e-14)));
        CHECK(close<T>(a.G_AC, abs(delta) * sqrt(var_ab), T(1e-13)));
        CHECK(close<T>(a.U_DC, c11 - delta * (T(1) - mean_a4), T(1e-14)));
        CHECK(close<T>(a.U_AC, abs(delta) * sqrt(var_a4), T(1e-13)));
        CHECK(close<T>(a.B_DC, (c11 + T(D - 1) * c12) / T(D), T(1e-14)));
        if constexpr (D == 3) {
            // Universal index of cubic crystals, A^U = 6/5 (sqrt(a) - 1/sqrt(a))^2 with the Zener
            // ratio a = 2 C44 / (C11 - C12) (Ranganathan & Ostoja-Starzewski 2008).
            const T zener = T(2) * c44 / (c11 - c12);
            const T au = T(6) / T(5) * (sqrt(zener) - T(1) / sqrt(zener)) *
                         (sqrt(zener) - T(1) / sqrt(zener));
            CHECK(close<T>(voigt_reuss_averages<D, T>(Cm).A_U, au, T(1e-12), T(1e-3)));
        }
    }
}

TEST_CASE_TEMPLATE("paper convention scales the shear probe by 2", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    std::mt19937_64 rng(17);
    const voigt_matrix<D, T> Cm =
        test::random_symmetric<D, T>(rng) + T(6) * voigt_matrix<D, T>::Identity();
    const auto e = anisotropy<D, T>(Cm, convention::engineering);
    const auto p = anisotropy<D, T>(Cm, convention::paper);
    CHECK(close<T>(p.G_DC, T(4) * e.G_DC, T(1e-14)));
    CHECK(close<T>(p.G_AC, T(4) * e.G_AC, T(1e-14)));
    CHECK(close<T>(p.A_G, e.A_G, T(1e-14)));
    CHECK(close<T>(p.A_C, e.A_C / T(2), T(1e-14)));
    CHECK(p.U_AC == e.U_AC);
    CHECK(p.B_DC == e.B_DC);
    CHECK(parse_convention("paper") == convention::paper);
    CHECK(parse_convention(to_string(convention::engineering)) == convention::engineering);
    CHECK_THROWS_AS(parse_convention("voigt"), std::invalid_argument);
}

TEST_CASE("3D closed forms reproduce the paper's Appendix F for G_DC, G_AC, U_AC but not B_DC") {
    // Printed G_DC = 4/15 (C11 - C12 - C13 + C22 - C23 + C33 + 3 (C44 + C55 + C66)) is the paper
    // convention. The printed B_DC = (C11 + 2 C12 + 2 C13 + 3 C22 + 2 C23 + 3 C33)/9 is a
    // misprint: the integral gives unit coefficients on C22 and C33 (docs/ANISOTROPY.md).
    std::mt19937_64 rng(8);
    const voigt_matrix<3, double> c = test::random_symmetric<3, double>(rng);
    const auto p = anisotropy<3, double>(c, convention::paper);
    const double g = 4.0 / 15 *
                     (c(0, 0) - c(0, 1) - c(0, 2) + c(1, 1) - c(1, 2) + c(2, 2) +
                      3 * (c(3, 3) + c(4, 4) + c(5, 5)));
    CHECK(close(p.G_DC, g, 1e-14, 1.0));
    const double b_int =
        (c(0, 0) + 2 * c(0, 1) + 2 * c(0, 2) + c(1, 1) + 2 * c(1, 2) + c(2, 2)) / 9;
    const double b_printed =
        (c(0, 0) + 2 * c(0, 1) + 2 * c(0, 2) + 3 * c(1, 1) + 2 * c(1, 2) + 3 * c(2, 2)) / 9;
    CHECK(close(p.B_DC, b_int, 1e-14, 1.0));
    CHECK_FALSE(close(p.B_DC, b_printed, 1e-3, 1.0));
    // Two terms of the printed (U_AC)^2, checked on single-entry tensors.
    voigt_matrix<3, double> e11 = voigt_matrix<3, double>::Zero();
    e11(0, 0) = 1;
    CHECK(close(anisotropy<3, double>(e11).U_AC, std::sqrt(16.0 / 225), 1e-14));
    voigt_matrix<3, double> e45 = voigt_matrix<3, double>::Zero();
    e45(3, 4) = e45(4, 3) = 1;
    CHECK(close(anisotropy<3, double>(e45, convention::paper).G_AC, std::sqrt(64.0 / 35), 1e-14));
}

TEST_CASE_TEMPLATE("universal index is non-negative for stable tensors and flags singular ones", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    // Random tensors are mostly unstable (a random cubic part alone often is): draw until 20
    // stable ones have been checked, at weak and strong triclinic parts.
    std::mt19937_64 rng(21);
    int stable = 0, trials = 0;
    for (; stable < 20 && trials < 20000; ++trials) {
        const auto r = random_elastic_tensor<D, T>(T(trials % 2 ? 0.05 : 0.5), rng);
        if (!r.stable)
            continue;
        ++stable;
        const auto vr = voigt_reuss_averages<D, T>(r.C);
        CHECK(vr.defined);
        CHECK(vr.A_U >= T(-1e-12));
        CHECK(vr.G_V >= vr.G_R * (T(1) - T(1e-12))); // Voigt bound >= Reuss bound
        CHECK(vr.K_V >= vr.K_R * (T(1) - T(1e-12)));
    }
    CAPTURE(trials);
    REQUIRE(stable == 20);
    voigt_matrix<D, T> sing = isotropic_tensor<D, T>(T(1), T(1));
    sing(D, D) = 0; // a vanishing shear stiffness: G_R = 0
    const auto vr = voigt_reuss_averages<D, T>(sing);
    CHECK_FALSE(vr.defined);
    CHECK(std::isnan(vr.A_U)); // undefined is NaN (JSON null), never a number
}

TEST_CASE_TEMPLATE("A_G, A_C and A_U are NaN with their flag where undefined, and ensembles skip "
                   "A_C",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    const voigt_matrix<D, T> neg = isotropic_tensor<D, T>(T(1), T(-0.1)); // G_DC < 0 < B_DC
    const auto a = anisotropy<D, T>(neg);
    CHECK(a.G_DC < 0);
    CHECK(a.B_DC > 0);
    CHECK_FALSE(a.A_G_defined);
    CHECK(std::isnan(a.A_G));
    CHECK_FALSE(a.A_C_defined);
    CHECK(std::isnan(a.A_C));
    // Invertible, G_R < 0: A^U's formula gives a number, which means nothing.
    const auto vr = voigt_reuss_averages<D, T>(neg);
    CHECK(vr.G_R < 0);
    CHECK_FALSE(vr.defined);
    CHECK(std::isnan(vr.A_U));
    // G_DC < 0 and B_DC < 0: the product is positive, A_C still undefined.
    const auto both = anisotropy<D, T>(isotropic_tensor<D, T>(T(-1), T(-0.1)));
    CHECK(both.G_DC < 0);
    CHECK(both.B_DC < 0);
    CHECK_FALSE(both.A_C_defined);
    CHECK(std::isnan(both.A_C));
    const auto good = anisotropy<D, T>(cubic_tensor<D, T>(T(3), T(1), T(2)));
    CHECK((good.A_G_defined && good.A_C_defined));
    const auto b = anisotropy<D, T>(cubic_tensor<D, T>(T(3), T(1), T(2)));
    ensemble_anisotropy<T> ens;
    ens.add(a);
    ens.add(b);
    CHECK(ens.count == 2);
    CHECK(ens.count_C == 1);
    CHECK(close<T>(ens.A_C(), b.A_C, T(1e-15)));
    CHECK(close<T>(ens.A_G(), (a.G_AC + b.G_AC) / (a.G_DC + b.G_DC), T(1e-15)));
}

TEST_CASE_TEMPLATE("a positive-definite cubic (square) tensor has A_G below its C44 -> 0 limit", C,
                   GRANVOX_DIMS) {
    // For a cubic tensor the shear response to Gamma = sym(n m^T), n . m = 0, is
    // C44 + (C' - C44) g with g = 2 sum_i n_i^2 m_i^2 in [0, 1] and C' = (C11 - C12)/2, so
    // A_G = |C' - C44| sd(g) / (C44 + (C' - C44) <g>): with C44, C' > 0 it is largest as C44 -> 0,
    // where it is sd(g)/<g> (3D: 0.6547), or as C' -> 0, sd(g)/(1 - <g>). The moments of g by
    // Monte Carlo over random orthonormal pairs (an independent route), against the library's A_G
    // of the limit tensor, which bounds A_G of random positive-definite cubic tensors (the
    // paper's Appendix E: a stable, strongly cubic tensor cannot be strongly shear-anisotropic).
    constexpr int D = C::D;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> normal;
    double s1 = 0, s2 = 0;
    const int samples = 400000;
    for (int k = 0; k < samples; ++k) {
        vec<D, double> n, m;
        for (int a = 0; a < D; ++a) {
            n[a] = normal(rng);
            m[a] = normal(rng);
        }
        n.normalize();
        m -= m.dot(n) * n;
        m.normalize();
        double g = 0;
        for (int a = 0; a < D; ++a)
            g += 2 * n[a] * n[a] * m[a] * m[a];
        s1 += g;
        s2 += g * g;
    }
    const double mean = s1 / samples, sd = std::sqrt(s2 / samples - mean * mean);
    const double upper = std::max(sd / mean, sd / (1 - mean));
    const auto limit = [](double c11, double c12, double c44) {
        return anisotropy<D, double>(cubic_tensor<D, double>(c11, c12, c44)).A_G;
    };
    const double bound = std::max(limit(2, 0, 1e-12), limit(1 + 1e-12, 1, 1));
    CHECK(bound == doctest::Approx(upper).epsilon(5e-3));
    if constexpr (D == 3)
        CHECK(bound == doctest::Approx(0.6547).epsilon(1e-3));
    std::uniform_real_distribution<double> u(-1, 1);
    double largest = 0;
    for (int k = 0; k < 20000; ++k) {
        const double c11 = u(rng), c12 = u(rng), c44 = u(rng);
        if (!(c11 > c12 && c11 + (D - 1) * c12 > 0 && c44 > 0))
            continue; // not positive definite
        largest =
            std::max(largest, anisotropy<D, double>(cubic_tensor<D, double>(c11, c12, c44)).A_G);
    }
    CHECK(largest < bound);
    CHECK(largest > 0.9 * bound); // the bound is approached
}
