/// @file elastic_inversion.test.cpp  The elastic tensor from directional measurements: the
/// derivatives the wave fit uses against finite differences, the linear relations against the
/// Christoffel matrix, exact data recovered, too few data flagged, noise propagated at its own
/// order, and bad data refused, in 2D and 3D.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

#include <boost/random/normal_distribution.hpp>

#include "granvox/tensor/elastic_inversion.hpp"
#include "support/configs.hpp"

using namespace granvox;
using granvox::test::close;

namespace {

/// A positive-definite tensor well away from any symmetry: cubic plus a triclinic part.
template <int D>
voigt_matrix<D, double> anisotropic_tensor(std::mt19937_64& rng) {
    voigt_matrix<D, double> C = cubic_tensor<D, double>(3.0, 1.2, 1.0);
    C += 0.15 * test::random_symmetric<D, double>(rng);
    const double lo = Eigen::SelfAdjointEigenSolver<voigt_matrix<D, double>>(C).eigenvalues()[0];
    REQUIRE(lo > 0);
    return C;
}

} // namespace

TEST_CASE_TEMPLATE("the fit's rows are the quadratic forms they stand for", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(3);
    const voigt_matrix<D, double> A = test::random_symmetric<D, double>(rng);
    CHECK((voigt_of<D>(fit_vector_of<D>(A)) - A).norm() <= 1e-14 * A.norm());
    const voigt_matrix<D, double> K = to_kelvin<D, double>(A);
    const voigt_vector<D, double> u = voigt_vector<D, double>::Random();
    CHECK(close(quadratic_form_row<D>(u).dot(fit_vector_of<D>(A)), u.dot(K * u), 1e-13));
    // The Kelvin dyad is the Voigt strain with the shears scaled: sqrt 2 eps_ij = gamma / sqrt 2.
    const vec<D, double> a = vec<D, double>::Random(), b = vec<D, double>::Random();
    const mat<D, double> ab = a * b.transpose();
    const voigt_vector<D, double> e = strain_to_voigt<D>(mat<D, double>((ab + ab.transpose()) / 2));
    for (int m = 0; m < voigt_size<D>; ++m)
        CHECK(close(kelvin_dyad<D>(a, b)[m], e[m] / kelvin_weight<D, double>(m), 1e-14));
    // The wave modulus as w^T C w, and the two linear relations, against the Christoffel
    // matrix itself.
    const voigt_matrix<D, double> C = anisotropic_tensor<D>(rng);
    const vec<D, double> n = test::random_rotation<D, double>(rng).col(0);
    const mat<D, double> G = christoffel<D>(C, n);
    const auto modes = wave_modes<D>(C, n, 1.0);
    double trace_row = 0;
    for (int i = 0; i < D; ++i)
        trace_row += quadratic_form_row<D>(kelvin_dyad<D>(vec<D, double>::Unit(i), n))
                         .dot(fit_vector_of<D>(C));
    CHECK(close(trace_row, G.trace(), 1e-13));
    const double M = quadratic_form_row<D>(kelvin_dyad<D>(n, n)).dot(fit_vector_of<D>(C));
    CHECK(close(M, longitudinal_modulus<D>(C, n), 1e-13));
    CHECK(modes[0].modulus >= M - 1e-13);
    for (const auto& w : modes)
        CHECK(
            close(quadratic_form_row<D>(kelvin_dyad<D>(w.polarisation, n)).dot(fit_vector_of<D>(C)),
                  w.modulus, 1e-12));
}

TEST_CASE_TEMPLATE("the wave-modulus derivatives equal finite differences", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(5);
    const voigt_matrix<D, double> C = anisotropic_tensor<D>(rng);
    const vec<D, double> n = test::random_rotation<D, double>(rng).col(0);
    const auto modes = wave_modes<D>(C, n, 1.0);
    const fit_vector<D> x = fit_vector_of<D>(C);
    const double h = 1e-6;
    for (int mode = 0; mode < D; ++mode) {
        const fit_vector<D> row =
            quadratic_form_row<D>(kelvin_dyad<D>(modes[std::size_t(mode)].polarisation, n));
        for (int k = 0; k < independent_constants<D>; ++k) {
            fit_vector<D> up = x, down = x;
            up[k] += h;
            down[k] -= h;
            const double fd =
                (wave_modes<D>(voigt_of<D>(up), n, 1.0)[std::size_t(mode)].modulus -
                 wave_modes<D>(voigt_of<D>(down), n, 1.0)[std::size_t(mode)].modulus) /
                (2 * h);
            CHECK(std::abs(fd - row[k]) <= 1e-7);
        }
    }
}

TEST_CASE_TEMPLATE("the fit's Jacobian equals finite differences of its residuals", Cfg,
                   GRANVOX_DIMS) {
    // With some moduli not measured (NaN rows dropped, the rows of a direction grouped) and with
    // fewer data than unknowns (the anchor rows): df against central differences of operator().
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(19);
    const voigt_matrix<D, double> C = anisotropic_tensor<D>(rng);
    for (const int K : {D == 3 ? 12 : 5, D == 3 ? 4 : 1}) {
        auto m = wave_measurements_of<D>(C, measurement_directions<D>(K));
        m.moduli[0][std::size_t(D - 1)] = std::nan("");
        if (K > 1)
            m.moduli[1][0] = std::nan("");
        const auto rows = detail::flatten<D>(m);
        const fit_vector<D> x0 = fit_vector_of<D>(isotropic_tensor<D, double>(1.0, 0.7));
        const detail::wave_functor<D> f(rows, x0);
        CHECK(f.values() ==
              rows.rows + (rows.rows < independent_constants<D> ? independent_constants<D> : 0));
        const Eigen::VectorXd x = fit_vector_of<D>(C); // distinct eigenvalues: differentiable
        typename detail::wave_functor<D>::JacobianType J(f.values(), independent_constants<D>);
        f.df(x, J);
        const double h = 1e-6;
        for (int k = 0; k < independent_constants<D>; ++k) {
            Eigen::VectorXd up = x, down = x;
            up[k] += h;
            down[k] -= h;
            Eigen::VectorXd fu(f.values()), fd(f.values());
            f(up, fu);
            f(down, fd);
            CHECK(((fu - fd) / (2 * h) - J.col(k)).norm() <= 1e-6 * (1 + J.col(k).norm()));
        }
    }
}

TEST_CASE_TEMPLATE("exact wave data give C back; too few are flagged", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(7);
    const voigt_matrix<D, double> C = anisotropic_tensor<D>(rng);
    inversion_options o;
    o.starts = 4;
    const int K = D == 3 ? 15 : 5;
    const auto fit =
        fit_wave_moduli<D>(wave_measurements_of<D>(C, measurement_directions<D>(K)), o);
    CHECK(fit.measured == K * D);
    CHECK(fit.determined);
    CHECK(fit.rank == independent_constants<D>);
    CHECK(fit.rms_residual < 1e-12);
    CHECK((fit.C - C).norm() <= 1e-9 * C.norm());
    CHECK(fit.alternatives == 0);
    // Fewer moduli than unknowns: a fit that matches them, and says it is not determined.
    const auto few = fit_wave_moduli<D>(
        wave_measurements_of<D>(C, measurement_directions<D>(D == 3 ? 3 : 1)), o);
    CHECK_FALSE(few.determined);
    CHECK(few.rank < independent_constants<D>);
    CHECK(few.rms_residual < 1e-8);
    // Only the P waves (the S moduli not measured: NaN): fitted to round-off.
    for (const bool isotropic : {false, true}) {
        const voigt_matrix<D, double> T = isotropic ? isotropic_tensor<D, double>(1.5, 1.0) : C;
        auto p_only = wave_measurements_of<D>(T, measurement_directions<D>(30));
        for (auto& m : p_only.moduli)
            for (int k = 1; k < D; ++k)
                m[std::size_t(k)] = std::nan("");
        const auto p = fit_wave_moduli<D>(p_only, o);
        CHECK(p.measured == 30);
        CHECK(p.rms_residual < 1e-10);
        // Isotropic: P data fix lambda + 2 mu, not mu; the fit must not claim one C (at a fit
        // whose P and S moduli coincide, every polarisation is a P one and the rank is full,
        // but other starts end elsewhere).
        if (isotropic)
            CHECK((!p.determined || p.alternatives > 0));
    }
}

TEST_CASE_TEMPLATE("noise in the wave data moves C at its own order", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(11);
    const voigt_matrix<D, double> C = anisotropic_tensor<D>(rng);
    auto m = wave_measurements_of<D>(C, measurement_directions<D>(D == 3 ? 30 : 10));
    boost::random::normal_distribution<double> normal(0.0, 1.0);
    const double sigma = 1e-4;
    for (auto& a : m.moduli)
        for (auto& v : a)
            v *= 1 + sigma * normal(rng);
    inversion_options o;
    o.starts = 4;
    const auto fit = fit_wave_moduli<D>(m, o);
    CHECK(fit.determined);
    const double error = (fit.C - C).norm() / C.norm();
    CHECK(error < 10 * sigma);
    CHECK(error > 1e-3 * sigma); // the noise is felt: the fit is not the truth by accident
    CHECK(fit.rms_residual < 2 * sigma);
    CHECK(fit.rms_residual > 0.1 * sigma);
}

TEST_CASE_TEMPLATE("Young's and shear moduli give C back by one linear fit", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(13);
    const voigt_matrix<D, double> C = anisotropic_tensor<D>(rng);
    // 2D: G(theta) = G(theta + 90 deg) holds only the Fourier modes 0 and 4 of theta, E the modes
    // 0, 2, 4: five angles are needed.
    const int K = D == 3 ? 10 : 5;
    const auto fit =
        fit_engineering_moduli<D>(modulus_measurements_of<D>(C, measurement_directions<D>(K)));
    CHECK(fit.measured == K * D);
    CHECK(fit.determined);
    CHECK(fit.invertible);
    CHECK(fit.rms_residual < 1e-12);
    CHECK((fit.C - C).norm() <= 1e-10 * C.norm());
    // Young's moduli alone see only the totally symmetric part of S: rank 15 (2D 5).
    auto young_only = modulus_measurements_of<D>(C, measurement_directions<D>(30));
    young_only.shear_planes.clear();
    young_only.shear.clear();
    const auto e = fit_engineering_moduli<D>(young_only);
    CHECK(e.rank == (D == 3 ? 15 : 5));
    CHECK_FALSE(e.determined);
}

TEST_CASE_TEMPLATE("bad measurements and options are refused with their names", Cfg, GRANVOX_DIMS) {
    constexpr int D = Cfg::D;
    std::mt19937_64 rng(17);
    const voigt_matrix<D, double> C = anisotropic_tensor<D>(rng);
    auto m = wave_measurements_of<D>(C, measurement_directions<D>(6));
    inversion_options o;
    o.starts = 0;
    CHECK_THROWS_WITH_AS(fit_wave_moduli<D>(m, o), "starts must be >= 1, got 0", parameter_error);
    auto zero = m;
    zero.directions[2].setZero();
    CHECK_THROWS_WITH_AS(fit_wave_moduli<D>(zero), "wave direction 2 is zero or not finite",
                         std::invalid_argument);
    auto short_list = m;
    short_list.moduli.pop_back();
    CHECK_THROWS_WITH_AS(fit_wave_moduli<D>(short_list), doctest::Contains("6 directions but 5"),
                         std::invalid_argument);
    auto infinite = m;
    infinite.moduli[1][0] = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH_AS(fit_wave_moduli<D>(infinite),
                         "wave modulus 0 of direction 1 is not finite", std::invalid_argument);
    auto none = m;
    for (auto& a : none.moduli)
        a.fill(std::nan(""));
    CHECK_THROWS_WITH_AS(fit_wave_moduli<D>(none), "wave data: no modulus measured",
                         std::invalid_argument);
    auto e = modulus_measurements_of<D>(C, measurement_directions<D>(4));
    e.shear_planes[0][1] = e.shear_planes[0][0];
    CHECK_THROWS_WITH_AS(fit_engineering_moduli<D>(e),
                         doctest::Contains("shear plane 0: m is not perpendicular to n"),
                         std::invalid_argument);
    e = modulus_measurements_of<D>(C, measurement_directions<D>(4));
    e.young[1] = 0;
    CHECK_THROWS_WITH_AS(fit_engineering_moduli<D>(e), "Young's modulus 1 is zero or not finite",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(fit_engineering_moduli<D>(modulus_measurements<D>{}),
                         "modulus data: nothing measured", std::invalid_argument);
}
