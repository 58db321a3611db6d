/// @file design.test.cpp  The design search (packing/design.hpp) and what it stands on: the
/// genetic algorithm (core/genetic.hpp) on a problem with a known optimum, Spearman's rank
/// correlation (core/statistics.hpp) against its closed form, the design scores against
/// closed-form tensors, and the search itself in 2D and 3D on a small library: its surrogate
/// optimum against exhaustive enumeration, a target only one homogeneous tessellation reaches,
/// the design never worse than the best homogeneous tessellation, every candidate's numbers
/// against an independent route.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "granvox/packing/condensed_tessellation.hpp"
#include "granvox/packing/design.hpp"
#include "support/configs.hpp"

using namespace granvox;

namespace {

/// Matches of g with a hidden pattern: one optimum, the pattern itself.
struct pattern_fitness {
    std::vector<int> hidden;
    long calls = 0;
    double operator()(const std::vector<int>& g) {
        ++calls;
        double f = 0;
        for (std::size_t k = 0; k < g.size(); ++k)
            f += g[k] == hidden[k] ? 1.0 : 0.0;
        return f;
    }
};

/// The isotropic Voigt matrix lambda d_ij d_kl + mu (d_ik d_jl + d_il d_jk).
template <int D>
voigt_matrix<D, double> isotropic(double lambda, double mu) {
    voigt_matrix<D, double> C = voigt_matrix<D, double>::Zero();
    for (int i = 0; i < D; ++i) {
        for (int j = 0; j < D; ++j)
            C(i, j) = lambda;
        C(i, i) += 2 * mu;
    }
    for (int m = D; m < voigt_size<D>; ++m)
        C(m, m) = mu;
    return C;
}

/// Three voxel packings jammed in unit FIX voxels at p = 1e-3 (damped Newton): 12 grains in
/// 2D, 8 in 3D (jamming is most of this test's time under the sanitizers).
template <int D>
std::vector<voxel_packing<D>> small_library() {
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.minimiser.which = minimize::method::newton;
    prm.target_pressure = 1e-3;
    int failed = 0;
    auto lib =
        jam_voxel_library<D>(D == 3 ? 8 : 12, 3, 1, prm, mat<D, double>::Identity(), &failed);
    REQUIRE(failed == 0);
    return lib;
}

/// Small searches: they must still find what the tests ask of them.
design_params<double> small_params(int candidates) {
    design_params<double> p;
    p.surrogate.population = 16;
    p.surrogate.generations = 25;
    p.refine.population = 5;
    p.refine.generations = 2;
    p.candidates = candidates;
    p.sample = 3;
    p.seed = 5;
    p.exhaustive = 0; // the genetic route (3^4 and 3^8 assignments would be enumerated)
    return p;
}

} // namespace

TEST_CASE("genetic algorithm: finds the one optimum, evaluates each genome once, keeps its best") {
    pattern_fitness f{{3, 0, 2, 1, 3, 2}};
    genetic_params prm;
    prm.population = 16;
    prm.generations = 60;
    prm.seed = 11;
    std::vector<double> best;
    const auto r =
        evolve(6, 4, prm, {}, std::ref(f), [&](int, int, double b, long) { best.push_back(b); });
    CHECK(r.best().genes == f.hidden);
    CHECK(r.best().fitness == 6.0);
    CHECK(long(r.evaluated.size()) == f.calls); // each distinct genome once
    std::set<std::vector<int>> distinct;
    for (std::size_t k = 0; k < r.evaluated.size(); ++k) {
        distinct.insert(r.evaluated[k].genes);
        if (k > 0)
            CHECK(r.evaluated[k - 1].fitness >= r.evaluated[k].fitness);
    }
    CHECK(distinct.size() == r.evaluated.size());
    for (std::size_t g = 1; g < best.size(); ++g)
        CHECK(best[g] >= best[g - 1]); // elitism
    SUBCASE("the same seed, the same search; a seed genome is in the first generation") {
        pattern_fitness f2{f.hidden};
        const auto r2 = evolve(6, 4, prm, {}, std::ref(f2), [](int, int, double, long) {});
        REQUIRE(r2.evaluated.size() == r.evaluated.size());
        for (std::size_t k = 0; k < r.evaluated.size(); ++k)
            CHECK(r2.evaluated[k].genes == r.evaluated[k].genes);
        double first = -1;
        evolve(6, 4, prm, {f.hidden}, std::ref(f2), [&](int gen, int, double b, long) {
            if (gen == 0)
                first = b;
        });
        CHECK(first == 6.0);
    }
    SUBCASE("a budget of evaluations stops it after the generation that reaches it") {
        genetic_params b = prm;
        b.max_evaluations = 20;
        pattern_fitness f3{f.hidden};
        const auto r3 = evolve(6, 4, b, {}, std::ref(f3), [](int, int, double, long) {});
        CHECK(r3.evaluated.size() >= 20);
        CHECK(r3.evaluated.size() < 20 + std::size_t(b.population));
        CHECK(r3.generations < b.generations);
    }
    SUBCASE("NaN fitness ranks last; bad settings and seeds are refused") {
        const auto r4 = evolve(
            2, 3, prm, {},
            [](const std::vector<int>& g) {
                return g[0] == 0 ? std::numeric_limits<double>::quiet_NaN() : double(g[1]);
            },
            [](int, int, double, long) {});
        CHECK(r4.best().fitness == 2.0);
        CHECK(r4.evaluated.back().fitness == -std::numeric_limits<double>::infinity());
        auto none = [](int, int, double, long) {};
        genetic_params bad = prm;
        bad.elite = bad.population;
        CHECK_THROWS_AS(evolve(6, 4, bad, {}, std::ref(f), none), std::invalid_argument);
        CHECK_THROWS_AS(evolve(6, 4, prm, {{0, 1}}, std::ref(f), none), std::invalid_argument);
        CHECK_THROWS_AS(evolve(6, 4, prm, {{0, 1, 2, 3, 4, 0}}, std::ref(f), none),
                        std::invalid_argument);
    }
}

TEST_CASE("rank correlation: the closed form without ties, a tie by hand, the degenerate cases") {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    for (int trial = 0; trial < 5; ++trial) {
        std::vector<double> a(17), b(17);
        for (std::size_t i = 0; i < a.size(); ++i) {
            a[i] = u(rng);
            b[i] = a[i] + 0.5 * u(rng);
        }
        // rho = 1 - 6 sum d^2 / (n (n^2 - 1)), d the differences of the ranks.
        const auto ra = ranks(a), rb = ranks(b);
        double d2 = 0;
        for (std::size_t i = 0; i < a.size(); ++i)
            d2 += (ra[i] - rb[i]) * (ra[i] - rb[i]);
        const double n = double(a.size());
        CHECK(rank_correlation(a, b) == doctest::Approx(1 - 6 * d2 / (n * (n * n - 1))));
        std::vector<double> e(a.size()), r(a.size());
        for (std::size_t i = 0; i < a.size(); ++i) {
            e[i] = std::exp(3 * a[i]);
            r[i] = -a[i];
        }
        CHECK(rank_correlation(a, e) == doctest::Approx(1.0));
        CHECK(rank_correlation(a, r) == doctest::Approx(-1.0));
    }
    // Ranks {0, 1.5, 1.5, 3} against {0, 1, 2, 3}: 4.5 / sqrt(4.5 * 5).
    CHECK(rank_correlation({1, 2, 2, 3}, {1, 2, 3, 4}) == doctest::Approx(4.5 / std::sqrt(22.5)));
    CHECK(std::isnan(rank_correlation({1, 1, 1}, {1, 2, 3})));
    CHECK(std::isnan(rank_correlation({1}, {2})));
    CHECK_THROWS_AS(rank_correlation({1, 2}, {1, 2, 3}), std::invalid_argument);
    CHECK(median({3, 1, 2}) == 2.0);
    CHECK(median({4, 1, 3, 2}) == 2.5);
    CHECK(std::isnan(median({})));
}

TEST_CASE_TEMPLATE("design scores: isotropic tensors, targets, refused targets", C,
                   test::config<2, double>, test::config<3, double>) {
    constexpr int D = C::D;
    const auto iso = isotropic<D>(2.0, 1.0);
    design_goal g;
    CHECK(std::abs(design_score<D, double>(iso, g)) < 1e-14); // A_G = G_AC / G_DC = 0
    g.objective = design_objective::A_C;
    CHECK(std::abs(design_score<D, double>(iso, g)) < 1e-14);
    // G_DC = 0: A_G undefined, the worst score.
    g.objective = design_objective::A_G;
    CHECK(design_score<D, double>(voigt_matrix<D, double>::Zero(), g) ==
          -std::numeric_limits<double>::infinity());
    // A uniaxial stiffening: A_G > 0.
    auto aniso = iso;
    aniso(0, 0) += 3;
    CHECK(design_score<D, double>(aniso, g) > 0.01);
    // An indefinite tensor (a negative shear modulus) scores unless positive definite is asked.
    auto soft = iso;
    soft(D, D) = -0.2;
    const auto a_soft = anisotropy<D, double>(soft, g.conv);
    CHECK(a_soft.G_DC != 0);
    CHECK(design_score<D, double>(soft, g) == doctest::Approx(a_soft.G_AC / a_soft.G_DC));
    CHECK(std::abs(design_score<D, double>(soft, g)) > 0.01);
    g.positive_definite = true;
    CHECK(design_score<D, double>(soft, g) == -std::numeric_limits<double>::infinity());
    CHECK(design_score<D, double>(aniso, g) > 0.01);
    g.positive_definite = false;
    g.objective = design_objective::target;
    g.target = {{{0, 0}, {D, D}}, {iso(0, 0), iso(D, D)}};
    CHECK(design_score<D, double>(iso, g) == 0.0);
    CHECK(design_score<D, double>(voigt_matrix<D, double>::Zero(), g) == doctest::Approx(-1.0));
    CHECK(design_score<D, double>(aniso, g) ==
          doctest::Approx(-3 / std::hypot(iso(0, 0), iso(D, D))));
    const int v = voigt_size<D>;
    for (const moduli_target& bad :
         {moduli_target{{}, {}}, moduli_target{{{0, v}}, {1.0}},
          moduli_target{{{0, 0}, {0, 0}}, {1.0, 2.0}}, moduli_target{{{0, 0}}, {0.0}},
          moduli_target{{{0, 0}}, {1.0, 2.0}}}) {
        g.target = bad;
        const auto score = [&] { return design_score<D, double>(iso, g); };
        CHECK_THROWS_AS(score(), std::invalid_argument);
    }
}

TEST_CASE_TEMPLATE("design search: surrogate optimum, a reachable target, never worse than "
                   "homogeneous",
                   C, test::config<2, double>, test::config<3, double>) {
    constexpr int D = C::D;
    static const auto library = small_library<D>(); // once, not once per subcase
    const int cells = lattice_cells<D>(2);

    SUBCASE("largest A_G") {
        const auto prm = small_params(3);
        std::set<std::string> stages;
        const auto r = design_search(library, prm, [&](const design_progress& p) {
            stages.insert(std::string(p.stage));
            CHECK(p.step <= p.steps);
        });
        CHECK(stages ==
              std::set<std::string>{"library", "surrogate", "homogeneous", "refine", "sample"});
        REQUIRE(r.usable.size() == 3);
        // The surrogate's optimum against every assignment (3^(2^D) of them).
        double exhaustive = -std::numeric_limits<double>::infinity();
        long codes = 1;
        for (int c = 0; c < cells; ++c)
            codes *= 3;
        for (long code = 0; code < codes; ++code) {
            long rest = code;
            voigt_matrix<D, double> mean = voigt_matrix<D, double>::Zero();
            for (int c = 0; c < cells; ++c, rest /= 3)
                mean += r.voxel_C[std::size_t(rest % 3)] / double(cells);
            exhaustive = std::max(exhaustive, design_score<D, double>(mean, prm.goal));
        }
        CHECK(r.best_surrogate.surrogate == doctest::Approx(exhaustive).epsilon(1e-12));
        // Held exterior: a homogeneous tessellation is its voxel, so the best homogeneous one
        // is the best voxel (all three simulated).
        double best_voxel = -std::numeric_limits<double>::infinity();
        for (const auto& c : r.voxel_C)
            best_voxel = std::max(best_voxel, design_score<D, double>(c, prm.goal));
        CHECK(r.best_homogeneous.truth == doctest::Approx(best_voxel).epsilon(1e-9));
        CHECK(r.best.truth >= r.best_homogeneous.truth);
        CHECK(r.best.truth == r.simulated.front().truth); // the best tessellation simulated
        MESSAGE(D << "D: best A_G " << r.best.truth << " homogeneous " << r.best_homogeneous.truth
                  << " surrogate's best " << r.best_surrogate.truth << " rank correlation "
                  << r.sample.rank_correlation << " / " << r.candidates.rank_correlation
                  << " C error " << r.sample.median_C_error << " sims " << r.simulations);
        // Every candidate's numbers by another route: C_ref by tessellation_reference (each voxel
        // measured again), the score from C_tess, the simulation repeated.
        const auto scaled = scaled_library(library);
        for (const auto& c : {r.best, r.best_homogeneous, r.simulated.back()}) {
            const auto ref = tessellation_reference(scaled, c.assign, prm.sim.measure);
            CHECK((c.C_ref - ref).norm() <= 1e-12 * ref.norm());
            CHECK(c.surrogate == design_score<D, double>(c.C_ref, prm.goal));
            if (c.relaxed && !c.unjammed)
                CHECK(c.truth == design_score<D, double>(c.C_tess, prm.goal));
        }
        const auto again = simulate_tessellation(scaled, r.best.assign, 2, prm.sim);
        CHECK((again.m.C() - r.best.C_tess).norm() <= 1e-12 * r.best.C_tess.norm());
        CHECK(r.sample.simulated == prm.sample); // distinct assignments (81 or 6561 here)
        CHECK(r.candidates.simulated >= 4);      // the refinement's first generation at least
        CHECK(r.simulations == long(r.simulated.size()));
        // The same seed gives the same design.
        const auto r2 = design_search(library, prm);
        CHECK(r2.best.assign == r.best.assign);
        CHECK(r2.best.truth == r.best.truth);
    }
    SUBCASE("a target: the C of voxel 1, which only its homogeneous tessellation reaches") {
        auto prm = small_params(1);
        // (scaled onto voxel 0's edge matrix, as the search scales every packing)
        const auto c1 = measure_voxel(library[1], library[0].h, prm.sim.measure).C();
        prm.goal.objective = design_objective::target;
        for (int m = 0; m < voigt_size<D>; ++m)
            for (int n = 0; n < voigt_size<D>; ++n) {
                prm.goal.target.entries.push_back({m, n});
                prm.goal.target.values.push_back(c1(m, n));
            }
        const auto r = design_search(library, prm);
        CHECK(r.best_homogeneous.assign == std::vector<int>(std::size_t(cells), 1));
        CHECK(r.best.truth >= -1e-10);
        CHECK(r.best.truth <= 0.0);
        CHECK(r.best_surrogate.surrogate >= -1e-14);
    }
    SUBCASE("every assignment where the budget allows: the true optimum") {
        // 2D: the 3^4 assignments of a 2 x 2 tessellation, interior vertex free; 3D: the 3 of a
        // single voxel (the same search; 3^8 simulations would take minutes under the
        // sanitizers).
        auto prm = small_params(1);
        const auto& lib = library;
        prm.n = D == 2 ? 2 : 1;
        const int voxels = lattice_cells<D>(prm.n);
        const long space = long(std::pow(double(lib.size()), voxels));
        prm.exhaustive = space;
        std::set<std::string> stages;
        const auto r = design_search(
            lib, prm, [&](const design_progress& p) { stages.insert(std::string(p.stage)); });
        CHECK(stages == std::set<std::string>{"library", "exhaustive"});
        CHECK(r.exhaustive);
        CHECK(r.space == double(space));
        CHECK(r.simulations == space);
        CHECK(long(r.simulated.size()) == space);
        CHECK(r.sample.simulated == space);
        double best = -std::numeric_limits<double>::infinity(), homogeneous = best;
        const auto scaled = scaled_library(lib);
        for (long code = 0; code < space; code += D == 2 ? 7 : 1) { // spot checks by hand
            std::vector<int> a(static_cast<std::size_t>(voxels));
            long rest = code;
            for (int c = 0; c < voxels; ++c, rest /= long(lib.size()))
                a[std::size_t(c)] = int(rest % long(lib.size()));
            const auto sim = simulate_tessellation(scaled, a, prm.n, prm.sim);
            const double t = sim.relaxation.converged() && !sim.unjammed
                                 ? design_score<D, double>(sim.m.C(), prm.goal)
                                 : -std::numeric_limits<double>::infinity();
            CHECK(r.best.truth >= t);
        }
        for (const auto& c : r.simulated) {
            best = std::max(best, c.truth);
            if (std::count(c.assign.begin(), c.assign.end(), c.assign[0]) == voxels)
                homogeneous = std::max(homogeneous, c.truth);
        }
        CHECK(r.best.truth == best);
        CHECK(r.best_homogeneous.truth == homogeneous);
        CHECK(r.best_surrogate.surrogate >= r.best.surrogate);
        // No tessellation scores: refused, not a best of -infinity.
        prm.goal.objective = design_objective::target;
        prm.goal.target = {{{0, 0}}, {1.0}};
        prm.sim.relax.max_iterations = 1; // nothing relaxes to 1e-30 in one step
        prm.sim.relax.force_tol = 1e-30;
        CHECK_THROWS_WITH_AS(design_search(lib, prm),
                             doctest::Contains("no simulated tessellation scores"),
                             std::invalid_argument);
    }
    SUBCASE("bad input is refused") {
        auto prm = small_params(1);
        CHECK_THROWS_AS(design_search(std::vector<voxel_packing<D>>{}, prm), std::invalid_argument);
        prm.goal.objective = design_objective::target; // no entries
        CHECK_THROWS_AS(design_search(library, prm), std::invalid_argument);
        prm = small_params(0);
        CHECK_THROWS_AS(design_search(library, prm), std::invalid_argument);
    }
}

TEST_CASE_TEMPLATE("condensed tessellation: the Schur route equals the simulated tessellation", C,
                   test::config<2, double>, test::config<3, double>) {
    constexpr int D = C::D;
    static const auto library = scaled_library(small_library<D>());
    const int cells = lattice_cells<D>(2);
    const long codes = long(std::pow(3, cells));
    // Assignments: the homogeneous ones, then a fixed stride through the others.
    std::vector<std::vector<int>> assignments;
    // (a few: each is simulated, under the sanitizers too)
    for (long code = 0; code < codes; code += D == 2 ? 5 : 2187) {
        std::vector<int> a(static_cast<std::size_t>(cells));
        long rest = code;
        for (int c = 0; c < cells; ++c, rest /= 3)
            a[std::size_t(c)] = int(rest % 3);
        assignments.push_back(a);
    }
    for (int k = 0; k < 3; ++k)
        assignments.push_back(std::vector<int>(std::size_t(cells), k));

    SUBCASE("every vertex held: the super-elements at the library states are exact") {
        tessellation_settings<double> set;
        set.hold = tessellation_hold::all;
        condensed_tessellation<D> ct(library, 2, set);
        CHECK(ct.free_dof() == 0);
        for (const auto& a : assignments) {
            const auto r = ct.evaluate(a, condensation::reference);
            const auto mean = tessellation_reference(library, a, set.measure, set.form);
            CHECK(relative_difference(r.C_stress, mean) < 1e-12);
            const auto sim = simulate_tessellation(library, a, 2, set);
            CHECK(relative_difference(r.C_stress, sim.m.C_stress) < 1e-10);
            CHECK(relative_difference(r.C_energy, sim.m.C_energy) < 1e-10);
            CHECK(r.zero_pivots == sim.m.linear.zero_pivots);
            CHECK(r.negative_pivots == sim.m.linear.negative_pivots);
        }
    }
    SUBCASE("interior vertices free: exact by Newton on the elimination; homogeneous at once") {
        tessellation_settings<double> set;
        condensed_tessellation<D> ct(library, 2, set);
        CHECK(ct.free_dof() == D * lattice_cells<D>(1)); // one interior vertex in 2 x 2 (x 2)
        int moved = 0;
        for (const auto& a : assignments) {
            const auto r = ct.evaluate(a);
            auto sim = simulate_tessellation(library, a, 2, set);
            REQUIRE(sim.relaxation.converged());
            REQUIRE_MESSAGE(r.converged, r.failure);
            CHECK(r.max_force <= std::max(set.relax.force_tol, r.force_floor));
            CHECK(r.energy == doctest::Approx(sim.scene.energy(sim.x)).epsilon(1e-12));
            CHECK(relative_difference(r.C_stress, sim.m.C_stress) < 1e-10);
            CHECK(relative_difference(r.C_energy, sim.m.C_energy) < 1e-10);
            CHECK(r.negative_pivots == sim.m.linear.negative_pivots);
            CHECK(unjammed<D, double>(r.zero_pivots, r.negative_pivots,
                                      elastic::moduli_eigenvalues<D, double>(r.C_stress))
                      .has_value() == sim.unjammed.has_value());
            moved += r.vertex_motion > 1e-6 ? 1 : 0;
            const bool homogeneous = std::count(a.begin(), a.end(), a[0]) == cells;
            if (homogeneous) { // balanced at the library states: the reference is exact
                const auto ref = ct.evaluate(a, condensation::reference);
                CHECK(relative_difference(ref.C_stress, sim.m.C_stress) < 1e-10);
                CHECK(r.vertex_motion < 1e-10);
            }
        }
        CHECK(moved > 0); // the heterogeneous ones relax: the Newton route is exercised
    }
    SUBCASE("freed exterior vertices: a minimum of the same energy has the same C") {
        tessellation_settings<double> set;
        set.free_exterior = 2;
        set.seed = 3;
        condensed_tessellation<D> ct(library, 2, set);
        int same = 0, tried = 0;
        for (std::size_t k = 0; k < assignments.size(); ++k, ++tried) {
            const auto r = ct.evaluate(assignments[k]);
            auto sim = simulate_tessellation(library, assignments[k], 2, set);
            REQUIRE_MESSAGE(r.converged, r.failure);
            const double e = sim.scene.energy(sim.x);
            if (std::abs(r.energy - e) <= 1e-12 * e) {
                ++same;
                CHECK(relative_difference(r.C_stress, sim.m.C_stress) < 1e-10);
                CHECK(relative_difference(r.C_energy, sim.m.C_energy) < 1e-10);
            }
        }
        CHECK(2 * same > tried);
    }
    SUBCASE("refused") {
        tessellation_settings<double> set;
        condensed_tessellation<D> ct(library, 2, set);
        CHECK_THROWS_AS(ct.evaluate({0}), std::invalid_argument);
        CHECK_THROWS_AS(ct.evaluate(std::vector<int>(std::size_t(cells), 3)),
                        std::invalid_argument);
        set.measure.method = elastic::method::finite;
        CHECK_THROWS_AS(condensed_tessellation<D>(library, 2, set), std::invalid_argument);
    }
}

TEST_CASE_TEMPLATE("dense Hessian: the sparse one, entry by entry", C, test::config<2, double>,
                   test::config<3, double>) {
    constexpr int D = C::D;
    static const auto library = scaled_library(small_library<D>());
    auto [t, y] = tessellate<flexible_scene<D>>(
        library, std::vector<int>(std::size_t(lattice_cells<D>(2)), 1), 2);
    y = t.set_free(y, std::vector<bool>(std::size_t(t.vertices()), true));
    const Eigen::MatrixXd sparse = Eigen::MatrixXd(t.hessian(y)), dense = t.dense_hessian(y);
    CHECK(sparse.norm() > 0);
    CHECK((sparse - dense).norm() <= 1e-14 * sparse.norm());
}
