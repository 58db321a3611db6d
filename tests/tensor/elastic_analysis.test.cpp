/// @file elastic_analysis.test.cpp  Kelvin form, directional moduli and their extremes, wave
/// speeds, closest symmetric tensors: each against closed forms, an independent route (rotated
/// compliance, finite differences, Haar quadrature) or dense sampling, in 2D and 3D.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "granvox/tensor/elastic_analysis.hpp"
#include "granvox/tensor/kelvin.hpp"
#include "granvox/tensor/quadrature.hpp"
#include "granvox/tensor/random.hpp"
#include "support/configs.hpp"

using namespace granvox;
using granvox::test::close;

namespace {

/// A random positive-definite tensor: a random symmetric matrix shifted by its smallest
/// eigenvalue plus `margin`.
template <int D>
voigt_matrix<D, double> random_positive(std::mt19937_64& rng, double margin = 0.3) {
    voigt_matrix<D, double> C = test::random_symmetric<D, double>(rng);
    const double lo = Eigen::SelfAdjointEigenSolver<voigt_matrix<D, double>>(C).eigenvalues()[0];
    return C + (margin - lo) * voigt_matrix<D, double>::Identity();
}

/// The compliance of C seen in the frame whose x axis is n (and y axis m): the independent route
/// to every directional modulus (E = 1/S'_xx, G = 1/S'_xy,xy, nu = -S'_xx,yy / S'_xx).
template <int D>
voigt_matrix<D, double> compliance_in_frame(const voigt_matrix<D, double>& C,
                                            const mat<D, double>& Q) {
    voigt_matrix<D, double> S;
    REQUIRE(compliance<D, double>(rotate<D, double>(C, mat<D, double>(Q.transpose())), S));
    return S;
}

constexpr double pi = std::numbers::pi;

/// Whether every tensor of class b is one of class a (the inclusions of the classes; a test
/// table, not the library's).
bool holds(symmetry_class a, symmetry_class b) {
    using S = symmetry_class;
    if (a == b || a == S::triclinic || a == S::oblique || b == S::isotropic)
        return true;
    switch (b) {
    case S::cubic:
    case S::hexagonal:
        return a == S::tetragonal || a == S::trigonal || a == S::orthorhombic || a == S::monoclinic;
    case S::tetragonal:
        return a == S::orthorhombic || a == S::monoclinic;
    case S::trigonal:
    case S::orthorhombic:
        return a == S::monoclinic;
    case S::square:
        return a == S::rectangular;
    default:
        return false;
    }
}

} // namespace

TEST_CASE_TEMPLATE("the Kelvin form is isometric and rotations act on it orthogonally", Cfg,
                   GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(11);
    const voigt_matrix<D, double> C = test::random_symmetric<D, double>(rng);
    double full = 0;
    for (int i = 0; i < D; ++i)
        for (int j = 0; j < D; ++j)
            for (int k = 0; k < D; ++k)
                for (int l = 0; l < D; ++l)
                    full += std::pow(tensor_component<D, double>(C, i, j, k, l), 2);
    CHECK(close(tensor_norm<D, double>(C), std::sqrt(full), 1e-14));
    const voigt_matrix<D, double> K = to_kelvin<D, double>(C);
    CHECK((from_kelvin<D, double>(K) - C).norm() <= 1e-14 * C.norm());
    CHECK(close(kelvin_to_vector<D, double>(K).norm(), K.norm(), 1e-14));
    CHECK((vector_to_kelvin<D, double>(kelvin_to_vector<D, double>(K)) - K).norm() <=
          1e-14 * K.norm());
    const mat<D, double> Q = test::random_rotation<D, double>(rng);
    const voigt_matrix<D, double> R = kelvin_rotation<D, double>(Q);
    CHECK((R * R.transpose() - voigt_matrix<D, double>::Identity()).norm() <= 1e-14);
    CHECK((to_kelvin<D, double>(rotate<D, double>(C, Q)) - R * K * R.transpose()).norm() <=
          1e-13 * K.norm());
}

TEST_CASE_TEMPLATE("directional moduli equal the rotated compliance", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(3);
    for (int trial = 0; trial < 10; ++trial) {
        const voigt_matrix<D, double> C = random_positive<D>(rng);
        voigt_matrix<D, double> S;
        REQUIRE(compliance<D, double>(C, S));
        const mat<D, double> Q = test::random_rotation<D, double>(rng);
        const vec<D, double> n = Q.col(0), m = Q.col(1);
        const voigt_matrix<D, double> Sp = compliance_in_frame<D>(C, Q);
        const int xy = voigt<D>.index[0][1];
        CHECK(close(young_modulus<D>(S, n), 1 / Sp(0, 0), 1e-12));
        CHECK(close(shear_modulus<D>(S, n, m), 1 / Sp(xy, xy), 1e-12));
        CHECK(close(poisson_ratio<D>(S, n, m), -Sp(0, 1) / Sp(0, 0), 1e-12, 1.0));
        CHECK(
            close(linear_compressibility<D>(S, n), Sp.row(0).template head<D>().sum(), 1e-12, 1.0));
        // C'_xxxx in the rotated frame.
        CHECK(close(longitudinal_modulus<D>(C, n),
                    rotate<D, double>(C, mat<D, double>(Q.transpose()))(0, 0), 1e-12));
        // Summed over D orthogonal directions, the linear compressibilities give the volume
        // compressibility 1/K_R.
        double sum = 0;
        for (int k = 0; k < D; ++k)
            sum += linear_compressibility<D>(S, vec<D, double>(Q.col(k)));
        CHECK(close(sum, 1 / voigt_reuss_averages<D, double>(C).K_R, 1e-12));
    }
}

TEST_CASE_TEMPLATE("an isotropic tensor has the textbook moduli in every direction", Cfg,
                   GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    const double lambda = 1.3, mu = 0.7;
    const voigt_matrix<D, double> C = isotropic_tensor<D, double>(lambda, mu);
    const double K = lambda + 2 * mu / D;
    const double E = D == 3 ? mu * (3 * lambda + 2 * mu) / (lambda + mu)
                            : 4 * mu * (lambda + mu) / (lambda + 2 * mu);
    const double nu = D == 3 ? lambda / (2 * (lambda + mu)) : lambda / (lambda + 2 * mu);
    const directional_extremes<D> x = directional_extremes_of<D>(C);
    CHECK(x.positive_definite);
    for (const auto* r : {&x.E, &x.G, &x.nu, &x.beta}) {
        CHECK(close(r->min.value, r->max.value, 1e-12));
    }
    CHECK(close(x.E.min.value, E, 1e-12));
    CHECK(close(x.G.min.value, mu, 1e-12));
    CHECK(close(x.nu.min.value, nu, 1e-12));
    CHECK(close(x.beta.min.value, 1 / (D * K), 1e-12));
    const hill_estimates h = hill_of<D>(voigt_reuss_averages<D, double>(C));
    CHECK(close(h.E, E, 1e-12));
    CHECK(close(h.nu, nu, 1e-12));
    CHECK(close(h.K, K, 1e-12));
    CHECK(close(h.G, mu, 1e-12));
    // Waves: v_P^2 = (lambda + 2 mu) / rho, v_S^2 = mu / rho, group velocity = v n.
    const double rho = 2.5;
    std::mt19937_64 rng(5);
    const vec<D, double> n = test::random_rotation<D, double>(rng).col(0);
    const auto modes = wave_modes<D>(C, n, rho);
    CHECK(close(modes[0].speed, std::sqrt((lambda + 2 * mu) / rho), 1e-13));
    CHECK(std::abs(modes[0].polarisation.dot(n)) == doctest::Approx(1).epsilon(1e-12));
    for (int k = 1; k < D; ++k)
        CHECK(close(modes[std::size_t(k)].speed, std::sqrt(mu / rho), 1e-13));
    for (const auto& w : modes)
        CHECK((w.group_velocity - w.speed * n).norm() <= 1e-12 * w.speed);
}

TEST_CASE("cubic extremes: E along <100> and <111>, shear and longitudinal waves in closed form") {
    // A cubic crystal with C11 - C12 - 2 C44 < 0 (E largest along <111>) and one with > 0.
    for (const auto& c : {std::array{3.0, 1.2, 1.4}, std::array{3.0, 1.2, 0.5}}) {
        const double c11 = c[0], c12 = c[1], c44 = c[2];
        const voigt_matrix<3, double> C0 = cubic_tensor<3, double>(c11, c12, c44);
        voigt_matrix<3, double> S;
        REQUIRE(compliance<3, double>(C0, S));
        const double s11 = S(0, 0), s12 = S(0, 1), s44 = S(3, 3);
        const double e100 = 1 / s11, e111 = 1 / (s11 - 2 * (s11 - s12 - s44 / 2) / 3);
        // Rotated at random: the extremes and their directions move with the crystal.
        std::mt19937_64 rng(9);
        const mat<3, double> Q = test::random_rotation<3, double>(rng);
        const voigt_matrix<3, double> C = rotate<3, double>(C0, Q);
        const directional_extremes<3> x = directional_extremes_of<3>(C);
        CHECK(close(x.E.min.value, std::min(e100, e111), 1e-12));
        CHECK(close(x.E.max.value, std::max(e100, e111), 1e-12));
        const vec<3, double> at_min = Q.transpose() * x.E.min.n; // in crystal axes
        const double along_111 = at_min.cwiseAbs().sum() / std::sqrt(3.0);
        if (e111 < e100)
            CHECK(along_111 == doctest::Approx(1).epsilon(1e-7));
        else
            CHECK(at_min.cwiseAbs().maxCoeff() == doctest::Approx(1).epsilon(1e-7));
        // Along <100>, <110>, <111> (crystal axes).
        const double rho = 1.7;
        auto speeds = [&](vec<3, double> d) {
            const auto w = wave_modes<3>(C, vec<3, double>(Q * d.normalized()), rho);
            return vec<3, double>(w[0].speed, w[1].speed, w[2].speed);
        };
        auto sorted = [rho](double a, double b, double c) {
            std::array<double, 3> v{a, b, c};
            std::sort(v.rbegin(), v.rend());
            return vec<3, double>(std::sqrt(v[0] / rho), std::sqrt(v[1] / rho),
                                  std::sqrt(v[2] / rho));
        };
        CHECK((speeds({1, 0, 0}) - sorted(c11, c44, c44)).norm() <= 1e-12);
        CHECK(
            (speeds({1, 1, 0}) - sorted((c11 + c12 + 2 * c44) / 2, c44, (c11 - c12) / 2)).norm() <=
            1e-12);
        CHECK((speeds({1, 1, 1}) -
               sorted((c11 + 2 * c12 + 4 * c44) / 3, (c11 - c12 + c44) / 3, (c11 - c12 + c44) / 3))
                  .norm() <= 1e-12);
    }
}

TEST_CASE("square 2D crystal: E extremes along x and the diagonal") {
    const voigt_matrix<2, double> C0 = cubic_tensor<2, double>(3.0, 1.0, 0.4);
    voigt_matrix<2, double> S;
    REQUIRE(compliance<2, double>(C0, S));
    const double e0 = 1 / S(0, 0), e45 = 1 / ((S(0, 0) + S(0, 1)) / 2 + S(2, 2) / 4);
    const voigt_matrix<2, double> C = rotate<2, double>(C0, rotation_2d(0.3));
    const directional_extremes<2> x = directional_extremes_of<2>(C);
    CHECK(close(x.E.min.value, std::min(e0, e45), 1e-12));
    CHECK(close(x.E.max.value, std::max(e0, e45), 1e-12));
}

TEST_CASE_TEMPLATE("the extremes of random tensors bound a dense sample and are attained", Cfg,
                   GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(17);
    const int dense = D == 3 ? 6000 : 20000;
    const int spins = D == 3 ? 48 : 1;
    for (int trial = 0; trial < 4; ++trial) {
        const voigt_matrix<D, double> C = random_positive<D>(rng, trial == 3 ? 0.02 : 0.5);
        voigt_matrix<D, double> S;
        REQUIRE(compliance<D, double>(C, S));
        const directional_extremes<D> x = directional_extremes_of<D>(C);
        const wave_extremes<D> w = wave_extremes_of<D>(C, 1.0);
        // Each extreme is the value at its own direction(s).
        CHECK(close(young_modulus<D>(S, x.E.min.n), x.E.min.value, 1e-12));
        CHECK(close(young_modulus<D>(S, x.E.max.n), x.E.max.value, 1e-12));
        CHECK(close(shear_modulus<D>(S, x.G.min.n, x.G.min.m), x.G.min.value, 1e-12));
        CHECK(close(shear_modulus<D>(S, x.G.max.n, x.G.max.m), x.G.max.value, 1e-12));
        CHECK(close(poisson_ratio<D>(S, x.nu.min.n, x.nu.min.m), x.nu.min.value, 1e-12, 1.0));
        CHECK(close(poisson_ratio<D>(S, x.nu.max.n, x.nu.max.m), x.nu.max.value, 1e-12, 1.0));
        CHECK(std::abs(x.G.max.n.dot(x.G.max.m)) <= 1e-12);
        double e_lo = 1e300, e_hi = -1e300, g_lo = 1e300, g_hi = -1e300, nu_lo = 1e300,
               nu_hi = -1e300, b_lo = 1e300, b_hi = -1e300;
        std::array<double, D> m_lo, m_hi;
        m_lo.fill(1e300);
        m_hi.fill(-1e300);
        for (const auto& n : direction_samples<D>(dense)) {
            const double e = young_modulus<D>(S, n), b = linear_compressibility<D>(S, n);
            e_lo = std::min(e_lo, e);
            e_hi = std::max(e_hi, e);
            b_lo = std::min(b_lo, b);
            b_hi = std::max(b_hi, b);
            const vec<D, double> u = perpendicular<D>(n);
            for (int s = 0; s < spins; ++s) {
                vec<D, double> m = u;
                if constexpr (D == 3)
                    m = std::cos(pi * s / spins) * u + std::sin(pi * s / spins) * n.cross(u);
                const double g = shear_modulus<D>(S, n, m), v = poisson_ratio<D>(S, n, m);
                g_lo = std::min(g_lo, g);
                g_hi = std::max(g_hi, g);
                nu_lo = std::min(nu_lo, v);
                nu_hi = std::max(nu_hi, v);
            }
            const auto modes = wave_modes<D>(C, n, 1.0);
            for (int k = 0; k < D; ++k) {
                m_lo[std::size_t(k)] =
                    std::min(m_lo[std::size_t(k)], modes[std::size_t(k)].modulus);
                m_hi[std::size_t(k)] =
                    std::max(m_hi[std::size_t(k)], modes[std::size_t(k)].modulus);
            }
        }
        // Not beaten by any sample, and within the sample's resolution of the best sample.
        auto bounds = [](double found_lo, double found_hi, double lo, double hi) {
            const double span = std::max(std::abs(hi - lo), std::abs(hi) * 1e-3);
            CHECK(found_lo <= lo + 1e-12 * std::abs(lo));
            CHECK(found_hi >= hi - 1e-12 * std::abs(hi));
            CHECK(lo - found_lo <= 2e-2 * span);
            CHECK(found_hi - hi <= 2e-2 * span);
        };
        bounds(x.E.min.value, x.E.max.value, e_lo, e_hi);
        bounds(x.G.min.value, x.G.max.value, g_lo, g_hi);
        bounds(x.nu.min.value, x.nu.max.value, nu_lo, nu_hi);
        bounds(x.beta.min.value, x.beta.max.value, b_lo, b_hi);
        for (int k = 0; k < D; ++k)
            bounds(w.modulus[std::size_t(k)].min.value, w.modulus[std::size_t(k)].max.value,
                   m_lo[std::size_t(k)], m_hi[std::size_t(k)]);
    }
}

TEST_CASE_TEMPLATE("the group velocity is the gradient of the frequency", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(23);
    const voigt_matrix<D, double> C = random_positive<D>(rng);
    const double rho = 1.3;
    const vec<D, double> n = test::random_rotation<D, double>(rng).col(0);
    const auto modes = wave_modes<D>(C, n, rho);
    // omega(k) = |k| v(k / |k|) for each mode (the modes keep their order near n).
    auto omega = [&](const vec<D, double>& k, int mode) {
        return k.norm() *
               wave_modes<D>(C, vec<D, double>(k.normalized()), rho)[std::size_t(mode)].speed;
    };
    const double h = 1e-6;
    for (int mode = 0; mode < D; ++mode) {
        vec<D, double> g;
        for (int j = 0; j < D; ++j) {
            const vec<D, double> e = vec<D, double>::Unit(j) * h;
            g[j] = (omega(n + e, mode) - omega(n - e, mode)) / (2 * h);
        }
        CHECK((g - modes[std::size_t(mode)].group_velocity).norm() <=
              1e-7 * modes[std::size_t(mode)].speed);
        // Its component along n is the phase velocity.
        CHECK(close(modes[std::size_t(mode)].group_velocity.dot(n), modes[std::size_t(mode)].speed,
                    1e-12));
    }
}

TEST_CASE_TEMPLATE("singular tensors are refused, indefinite ones flagged", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    voigt_matrix<D, double> C = isotropic_tensor<D, double>(1.0, 0.5);
    C.row(0).setZero();
    C.col(0).setZero();
    CHECK_THROWS_WITH_AS(directional_extremes_of<D>(C), doctest::Contains("singular"),
                         std::invalid_argument);
    std::mt19937_64 rng(29);
    voigt_matrix<D, double> I = random_positive<D>(rng, -0.2); // one eigenvalue -0.2
    const directional_extremes<D> x = directional_extremes_of<D>(I);
    CHECK_FALSE(x.positive_definite);
    // A cubic tensor with C44 < 0: 1/E = S11 > 0 along <100> and < 0 along <111> (2D: along the
    // diagonal), so E, and nu with it, take every value; the directions are those of 1/E's
    // extremes.
    const voigt_matrix<D, double> soft = cubic_tensor<D, double>(3.0, 1.2, -0.2);
    voigt_matrix<D, double> S;
    REQUIRE(compliance<D, double>(soft, S));
    const directional_extremes<D> u = directional_extremes_of<D>(soft);
    constexpr double inf = std::numeric_limits<double>::infinity();
    CHECK(u.E.min.value == -inf);
    CHECK(u.E.max.value == inf);
    CHECK(u.nu.min.value == -inf);
    CHECK(u.nu.max.value == inf);
    CHECK(std::isnan(u.E.ratio()));
    CHECK(1 / young_modulus<D>(S, u.E.min.n) < 0); // q's minimum, where E is about to be -inf
    CHECK(1 / young_modulus<D>(S, u.E.max.n) > 0);
    const wave_extremes<D> w = wave_extremes_of<D>(soft, 1.0);
    CHECK(w.modulus[D - 1].min.value < 0); // a shear wave that does not propagate
    CHECK(std::isnan(w.speed[D - 1][0]));
    CHECK_THROWS_WITH_AS(wave_extremes_of<D>(I, 0.0), doctest::Contains("density"),
                         std::invalid_argument);
    elastic_analysis_options o;
    o.symmetry_tolerance = -1;
    CHECK_THROWS_WITH_AS(analyse_elasticity<D>(I, o), doctest::Contains("symmetry_tolerance"),
                         parameter_error);
}

TEST_CASE_TEMPLATE("each symmetry class has its textbook number of constants", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    const auto& classes = symmetry_classes<D>();
    const std::vector<int> expected =
        D == 3 ? std::vector<int>{2, 3, 5, 6, 6, 9, 13, 21} : std::vector<int>{2, 3, 4, 6};
    REQUIRE(classes.size() == expected.size());
    for (std::size_t k = 0; k < classes.size(); ++k) {
        CHECK(classes[k].constants == expected[k]);
        // The projector is built (a wrong invariant-subspace dimension throws) and is one.
        const auto& res = projector<D>(k).residual;
        CHECK((res * res - res).norm() <= 1e-12);
        CHECK(int(std::lround(res.trace())) == independent_constants<D> - expected[k]);
    }
}

TEST_CASE_TEMPLATE("the symmetry objective's exact derivatives equal central differences", Cfg,
                   GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    constexpr int P = rotation_parameters<D>;
    using pvec = Eigen::Matrix<double, P, 1>;
    std::mt19937_64 rng(43);
    const voigt_matrix<D, double> K = to_kelvin<D, double>(test::random_symmetric<D, double>(rng));
    for (std::size_t k = 1; k + 1 < symmetry_classes<D>().size(); ++k) {
        CAPTURE(to_string(symmetry_classes<D>()[k].id));
        const detail::class_objective<D> f{K, projector<D>(k).residual};
        const mat<D, double> Q = test::random_rotation<D, double>(rng);
        const auto d = f.derivatives(Q);
        auto at = [&](const pvec& w) { return f(mat<D, double>(Q * rotation_exp<D>(w))); };
        const double h = 1e-4, f0 = at(pvec::Zero());
        for (int i = 0; i < P; ++i) {
            const pvec e = pvec::Unit(i) * h;
            CHECK(close((at(e) - at(-e)) / (2 * h), d.g[i], 1e-6, f0));
            for (int j = 0; j < P; ++j) {
                const pvec u = pvec::Unit(j) * h;
                const double fd = (at(e + u) - at(e - u) - at(u - e) + at(-e - u)) / (4 * h * h);
                CHECK(close(fd, d.H(i, j), 1e-5, f0));
            }
        }
    }
}

TEST_CASE_TEMPLATE("the closest isotropic tensor is the orientation average", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(31);
    const voigt_matrix<D, double> C = test::random_symmetric<D, double>(rng);
    // The Haar average of Q . C is the projection onto the isotropic tensors.
    voigt_matrix<D, double> mean = voigt_matrix<D, double>::Zero();
    const auto rule = haar_rule<D, double>();
    for (std::size_t q = 0; q < rule.rotations.size(); ++q)
        mean += rule.weights[q] * rotate<D, double>(C, rule.rotations[q]);
    const auto closest = closest_symmetric_tensors<D>(C);
    REQUIRE(closest.front().id == symmetry_class::isotropic);
    CHECK((closest.front().tensor - mean).norm() <= 1e-12 * C.norm());
    CHECK(
        close(closest.front().distance,
              tensor_norm<D, double>(voigt_matrix<D, double>(C - mean)) / tensor_norm<D, double>(C),
              1e-12));
}

TEST_CASE_TEMPLATE("tensors of a known class, rotated at random, give back their class and axes",
                   Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    constexpr int n = independent_constants<D>;
    std::mt19937_64 rng(37);
    const auto& classes = symmetry_classes<D>();
    for (std::size_t k = 0; k < classes.size(); ++k) {
        CAPTURE(to_string(classes[k].id));
        for (int trial = 0; trial < 3; ++trial) {
            // A generic member of the class in canonical axes, then rotated.
            kelvin_vector<D, double> v;
            std::normal_distribution<double> gauss;
            for (int i = 0; i < n; ++i)
                v[i] = gauss(rng);
            const kelvin_vector<D, double> member = v - projector<D>(k).residual * v;
            const voigt_matrix<D, double> C0 =
                from_kelvin<D, double>(vector_to_kelvin<D, double>(member));
            const mat<D, double> Q = test::random_rotation<D, double>(rng);
            const voigt_matrix<D, double> C = rotate<D, double>(C0, Q);
            const auto closest = closest_symmetric_tensors<D>(C);
            CHECK(most_symmetric_class<D>(closest, 1e-8) == classes[k].id);
            for (std::size_t j = 0; j < classes.size(); ++j) {
                CAPTURE(to_string(classes[j].id));
                // The class itself and every class that holds it are at distance 0; the more
                // symmetric classes are not.
                if (classes[j].constants < classes[k].constants)
                    CHECK(closest[j].distance > 1e-4);
                if (j == k || holds(classes[j].id, classes[k].id))
                    CHECK(closest[j].distance <= 1e-8);
            }
            // The axes found are symmetry axes of C: each generator of the class, placed on
            // them, leaves C unchanged.
            for (const auto& g : classes[k].generators) {
                const mat<D, double> A = closest[k].axes;
                CHECK(relative_difference(
                          rotate<D, double>(C, mat<D, double>(A * g * A.transpose())), C) <= 1e-8);
            }
            CHECK(relative_difference(closest[k].tensor, C) <= 1e-8);
        }
    }
}

TEST_CASE("the distances respect the inclusions of the 2D classes") {
    std::mt19937_64 rng(47);
    for (int trial = 0; trial < 20; ++trial) {
        const auto d = closest_symmetric_tensors<2>(
            random_elastic_tensor<2, double>(trial % 2 ? 0.05 : 5.0, rng).C);
        REQUIRE(d.size() == 4); // isotropic, square, rectangular, oblique
        CHECK(d[0].distance >= d[1].distance - 1e-10);
        CHECK(d[1].distance >= d[2].distance - 1e-10);
        CHECK(d[3].distance <= 1e-15);
    }
}

TEST_CASE("the distances respect the inclusions of the 3D classes") {
    std::mt19937_64 rng(41);
    for (int trial = 0; trial < 6; ++trial) {
        // Nearly cubic tensors (as the random-tensor ensemble draws them) and triclinic ones.
        const voigt_matrix<3, double> C =
            random_elastic_tensor<3, double>(trial < 3 ? 0.05 : 5.0, rng).C;
        const auto d = closest_symmetric_tensors<3>(C);
        auto at = [&](symmetry_class c) {
            for (const auto& t : d)
                if (t.id == c)
                    return t.distance;
            return -1.0;
        };
        using S = symmetry_class;
        const double eps = 1e-10;
        CHECK(at(S::isotropic) >= at(S::cubic) - eps);
        CHECK(at(S::isotropic) >= at(S::hexagonal) - eps);
        CHECK(at(S::cubic) >= at(S::tetragonal) - eps);
        CHECK(at(S::cubic) >= at(S::trigonal) - eps);
        CHECK(at(S::hexagonal) >= at(S::tetragonal) - eps);
        CHECK(at(S::hexagonal) >= at(S::trigonal) - eps);
        CHECK(at(S::tetragonal) >= at(S::orthorhombic) - eps);
        CHECK(at(S::trigonal) >= at(S::monoclinic) - eps);
        CHECK(at(S::orthorhombic) >= at(S::monoclinic) - eps);
        CHECK(at(S::monoclinic) >= 0);
        CHECK(at(S::triclinic) <= 1e-15);
    }
}
