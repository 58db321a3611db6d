/// @file linear_response.test.cpp  Linear response on jammed packings against the paper's
/// finite-strain protocol, and the hard cases: p = 1e-7 near-isostatic packings with rattlers,
/// N = 16 cells with several images of a pair, a packing with a negative eigenvalue of C, double
/// against long double, the Hessian spectrum, the pre-stress terms between the definitions.
#include <doctest/doctest.h>

#include "granvox/elastic/finite_strain.hpp"
#include "granvox/elastic/linear_response.hpp"
#include "granvox/minimize/fire.hpp"
#include "granvox/packing/jamming.hpp"
#include "support/configs.hpp"
#include "support/jammed.hpp"

using namespace granvox;

namespace {

template <int D, class T = double>
using jammed = test::jammed<D, T>;

template <int D>
jammed<D> make(int n, double p, std::uint64_t seed) {
    auto j = test::make_jammed<D>(n, p, seed);
    REQUIRE(j.result.converged);
    return j;
}

/// The same packing in long double (positions, radii and cell converted exactly).
template <int D>
jammed<D, long double> widen(const jammed<D>& j) {
    using L = long double;
    return {
        periodic_scene<D, harmonic, L>(periodic<D, L>(j.scene.boundary().cell().template cast<L>()),
                                       j.scene.radius().template cast<L>()),
        j.x.template cast<L>(),
        {}};
}

template <class M>
double rel(const M& a, const M& b) {
    return double((a - b).norm() / b.norm());
}

} // namespace

TEST_CASE_TEMPLATE("finite strain converges to linear response as gamma shrinks", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto j = make<D>(32, 1e-3, 3);
    const auto lr = elastic::linear_response(j.scene, j.x);
    REQUIRE(lr.ok);
    // Forward differences: error ~ gamma until the 1e-14 force tolerance takes over.
    double last = 1;
    for (const double gamma : {1e-3, 1e-4, 1e-5}) {
        CAPTURE(gamma);
        elastic::finite_strain_params<double> fp;
        fp.gamma = gamma;
        const auto fs = elastic::finite_strain(j.scene, j.x, fp);
        REQUIRE(fs.ok);
        CHECK(fs.relaxations == voigt_size<D>);
        const double err = rel(fs.C_stress, lr.C_stress);
        MESSAGE("forward gamma " << gamma << ": relative error " << err);
        CHECK(err < last);
        last = err;
    }
    // ... until round-off: a residual force of 1e-14 over a step of 1e-9 (the paper's) costs
    // more than the O(gamma) truncation at 1e-7.
    auto forward_error = [&](double gamma) {
        elastic::finite_strain_params<double> fp;
        fp.gamma = gamma;
        const auto fs = elastic::finite_strain(j.scene, j.x, fp);
        REQUIRE(fs.ok);
        return rel(fs.C_stress, lr.C_stress);
    };
    const double e7 = forward_error(1e-7), e9 = forward_error(1e-9);
    MESSAGE("forward gamma 1e-7: " << e7 << ", 1e-9: " << e9);
    CHECK(e9 > 3 * e7);
    // Central differences at a small step: both definitions to 6 significant digits.
    elastic::finite_strain_params<double> fp;
    fp.gamma = 1e-6;
    fp.scheme = elastic::difference::central;
    const auto fs = elastic::finite_strain(j.scene, j.x, fp);
    REQUIRE(fs.ok);
    CHECK(fs.relaxations == 2 * voigt_size<D>);
    CHECK(rel(fs.C_stress, lr.C_stress) < 1e-6);
    CHECK(rel(fs.C_energy, lr.C_energy) < 1e-6);
}

TEST_CASE_TEMPLATE("the two definitions differ by the pre-stress terms", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto j = make<D>(24, D == 2 ? 0.023 : 1e-2, 1);
    const auto lr = elastic::linear_response(j.scene, j.x);
    REQUIRE(lr.ok);
    const auto diff = elastic::stress_minus_energy<D, double>(lr.stress);
    CHECK(rel(voigt_matrix<D, double>(lr.C_stress - lr.C_energy), diff) < 1e-10);
    // Of order p: docs/PHYSICS.md quotes ~5 % for a 2D N = 24 packing at p = 0.023.
    const double frac = (lr.C_stress - lr.C_energy).norm() / lr.C_energy.norm();
    MESSAGE("|C^S - C^E| / |C^E| = " << frac);
    CHECK(frac > 1e-3);
    CHECK(frac < 0.3);
    // The energy definition is symmetric, the stress definition need not be.
    CHECK(elastic::asymmetry<D, double>(lr.C_energy) < 1e-12);
}

TEST_CASE_TEMPLATE("p = 1e-7: near-isostatic packings with rattlers, double against long double", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    int with_rattlers = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        CAPTURE(seed);
        auto j = make<D>(32, 1e-7, seed);
        const auto lr = elastic::linear_response(j.scene, j.x);
        REQUIRE(lr.ok);
        with_rattlers += lr.rattlers > 0;
        auto w = widen<D>(j);
        const auto ref = elastic::linear_response(w.scene, w.x);
        REQUIRE(ref.ok);
        const double err = double((lr.C_stress.template cast<long double>() - ref.C_stress).norm() /
                                  ref.C_stress.norm());
        MESSAGE("seed " << seed << ": rattlers " << lr.rattlers << ", lambda_min(H) "
                        << (lr.hessian_eigenvalues.empty() ? 0.0 : lr.hessian_eigenvalues[0])
                        << ", |C_double - C_long| / |C| = " << err);
        CHECK(err < 1e-7);
        // Keeping the rattlers leaves their zero modes in H: flagged, not a crash.
        if (lr.rattlers > 0) {
            elastic::linear_response_params<double> keep;
            keep.remove_rattlers = false;
            const auto bad = elastic::linear_response(j.scene, j.x, keep);
            CHECK_FALSE(bad.ok);
            CHECK(bad.zero_pivots >= 1);
            CHECK(!bad.diagnosis.empty());
        }
    }
    CHECK(with_rattlers > 0);
}

TEST_CASE_TEMPLATE("N = 16: several images of a pair, linear response against finite strain", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto j = make<D>(16, 1e-3, 2);
    const auto lr = elastic::linear_response(j.scene, j.x);
    REQUIRE(lr.ok);
    elastic::finite_strain_params<double> fp;
    fp.gamma = 1e-6;
    fp.scheme = elastic::difference::central;
    const auto fs = elastic::finite_strain(j.scene, j.x, fp);
    REQUIRE(fs.ok);
    CHECK(rel(fs.C_stress, lr.C_stress) < 1e-6);
    CHECK(rel(fs.C_energy, lr.C_energy) < 1e-6);
}

TEST_CASE_TEMPLATE("a packing with a negative eigenvalue of C is reported, not a failure", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    // At p N^2 ~ 1 a fraction of small PBC packings has G < 0 (Zhang et al., PRE 107, 054903):
    // search a few seeds, deterministically.
    bool found = false;
    for (std::uint64_t seed = 1; seed <= 60 && !found; ++seed) {
        auto j = make<D>(16, 4e-3, seed);
        const auto lr = elastic::linear_response(j.scene, j.x);
        if (!lr.ok)
            continue;
        const auto ev = elastic::moduli_eigenvalues<D, double>(lr.C_stress);
        if (ev[0] >= 0)
            continue;
        found = true;
        MESSAGE("seed " << seed << ": eigenvalues of C^S " << ev.transpose());
        CHECK(ev.allFinite());
        // The negative direction is real: the finite-strain protocol sees it too.
        elastic::finite_strain_params<double> fp;
        fp.gamma = 1e-7;
        fp.scheme = elastic::difference::central;
        const auto fs = elastic::finite_strain(j.scene, j.x, fp);
        REQUIRE(fs.ok);
        CHECK(elastic::moduli_eigenvalues<D, double>(fs.C_stress)[0] ==
              doctest::Approx(ev[0]).epsilon(1e-4));
    }
    CHECK(found);
}

TEST_CASE_TEMPLATE("the smallest Hessian eigenvalues: Lanczos on H^+ against a dense solve", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto j = make<D>(D == 2 ? 128 : 96, 1e-4, 5); // > 200 free coordinates: the Lanczos path
    elastic::linear_response_params<double> prm;
    prm.hessian_eigenvalues = 5;
    const auto lr = elastic::linear_response(j.scene, j.x, prm);
    REQUIRE(lr.ok);
    REQUIRE(lr.hessian_eigenvalues.size() == 5);
    const auto net = analyse_contacts<D, double>(j.scene.contacts(j.x), int(j.scene.size()));
    std::vector<Eigen::Index> keep;
    for (int k = 0; k < int(j.scene.size()); ++k)
        if (!net.rattler[std::size_t(k)])
            for (int a = 0; a < D; ++a)
                keep.push_back(D * k + a);
    const Eigen::MatrixXd h = Eigen::MatrixXd(j.scene.hessian(j.x))(keep, keep);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(h, Eigen::EigenvaluesOnly);
    // The translations: zero to the round-off of a dense eigensolver, ~ n eps max |lambda|.
    const double lambda_max = es.eigenvalues().cwiseAbs().maxCoeff();
    for (int i = 0; i < D; ++i)
        CHECK(std::abs(es.eigenvalues()[i]) <=
              double(h.rows()) * std::numeric_limits<double>::epsilon() * lambda_max);
    for (int i = 0; i < 5; ++i)
        CHECK(lr.hessian_eigenvalues[std::size_t(i)] ==
              doctest::Approx(es.eigenvalues()[D + i]).epsilon(1e-8));
}

TEST_CASE_TEMPLATE("the factorisations agree; supernodal falls back where H is indefinite", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    // long double has no supernodal factorisation, whatever the build.
    {
        auto j = make<D>(16, 1e-3, 1);
        auto w = widen<D>(j);
        elastic::linear_response_params<long double> prm;
        prm.factorisation = linalg::factorisation::supernodal;
        CHECK_THROWS_AS(elastic::linear_response(w.scene, w.x, prm), std::invalid_argument);
    }
    if constexpr (!linalg::have_supernodal<double>) {
        MESSAGE("built without CHOLMOD: supernodal is refused");
        auto j = make<D>(16, 1e-3, 1);
        elastic::linear_response_params<double> prm;
        prm.factorisation = linalg::factorisation::supernodal;
        CHECK_THROWS_AS(elastic::linear_response(j.scene, j.x, prm), std::invalid_argument);
    } else {
        auto j = make<D>(D == 2 ? 128 : 96, 1e-4, 5);
        elastic::linear_response_params<double> ps, pn;
        ps.factorisation = linalg::factorisation::simplicial;
        pn.factorisation = linalg::factorisation::supernodal;
        const auto a = elastic::linear_response(j.scene, j.x, ps);
        const auto b = elastic::linear_response(j.scene, j.x, pn);
        REQUIRE(a.ok);
        REQUIRE(b.ok);
        CHECK(a.factorisation == "simplicial");
        CHECK(b.factorisation == "supernodal");
        CHECK(b.factorisation_note.empty());
        CHECK(rel(b.C_stress, a.C_stress) < 1e-11);
        CHECK(rel(b.C_energy, a.C_energy) < 1e-11);
        REQUIRE(b.hessian_eigenvalues.size() == a.hessian_eigenvalues.size());
        for (std::size_t i = 0; i < a.hessian_eigenvalues.size(); ++i)
            CHECK(b.hessian_eigenvalues[i] ==
                  doctest::Approx(a.hessian_eigenvalues[i]).epsilon(1e-8));
        // automatic picks supernodal from supernodal_min_dof free coordinates on.
        elastic::linear_response_params<double> pa;
        pa.supernodal_min_dof = 1;
        CHECK(elastic::linear_response(j.scene, j.x, pa).factorisation == "supernodal");
        pa.supernodal_min_dof = b.free_dof + 1;
        CHECK(elastic::linear_response(j.scene, j.x, pa).factorisation == "simplicial");
    }
    // An unrelaxed overlapping configuration: H is indefinite. Both requests end in LDL^T,
    // which counts the same negative pivots; the result is flagged.
    const int n = 64;
    const auto r = bidisperse_radii<double>(n);
    const auto box = cube_for_fraction<D, double>(r, D == 2 ? 0.95 : 0.75);
    periodic_scene<D, harmonic, double> s(box, r);
    const Eigen::VectorXd x = random_positions<D, double>(box, n, 7);
    elastic::linear_response_params<double> ps;
    ps.factorisation = linalg::factorisation::simplicial;
    const auto a = elastic::linear_response(s, x, ps);
    CHECK_FALSE(a.ok);
    CHECK(a.negative_pivots > 0);
    if constexpr (linalg::have_supernodal<double>) {
        elastic::linear_response_params<double> pn;
        pn.factorisation = linalg::factorisation::supernodal;
        const auto b = elastic::linear_response(s, x, pn);
        CHECK_FALSE(b.ok);
        CHECK(b.factorisation == "simplicial");
        CHECK(b.factorisation_note.find("supernodal LL^T failed") == 0);
        CHECK(b.negative_pivots == a.negative_pivots);
        CHECK(rel(b.C_stress, a.C_stress) < 1e-12);
    }
}
