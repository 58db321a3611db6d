/// @file design.hpp  Designed tessellations (the paper's proposed future work): given a library
/// of voxel packings and a goal (the largest A_G or A_C, or a set of C_mn to reach), search the
/// assignments of library packings to the n^D voxels of a tessellation.
///
/// The search, design_search():
///  1. every library packing is scaled onto the first one's voxel (scaled_to) and measured alone
///     in held walls (measure_voxel); those that are unjammed there are left out;
///  2. a genetic algorithm (core/genetic.hpp) over assignments ranks them by a surrogate, the
///     score of the mean of the voxels' C (tessellation_reference, which the paper finds close to
///     C_tess), started from the best homogeneous assignments; it costs microseconds per
///     assignment, so it can look at thousands;
///  3. the best homogeneous tessellations (the `candidates` voxels of best score, each in every
///     voxel) are simulated (simulate_tessellation: assembled, relaxed to 1e-14, measured,
///     tested for unjamming): the baseline a design is to beat;
///  4. a random sample of assignments is simulated to measure how far the surrogate is from the
///     truth (rank correlation of the scores, relative error of C);
///  5. a second genetic algorithm refines on full simulations, its first generation the
///     `candidates` best distinct sets of voxels the surrogate found, the best homogeneous
///     assignment and the best one of the sample; elitism keeps them, so the design is the best
///     tessellation simulated, never worse than the best homogeneous one. The surrogate's
///     accuracy is measured again over the assignments the refinement simulated (near the
///     optimum, where it matters).
/// An unjammed or unrelaxed tessellation scores -infinity and is counted.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <boost/random/uniform_int_distribution.hpp>

#include "granvox/core/clock.hpp"
#include "granvox/core/enum_names.hpp"
#include "granvox/core/genetic.hpp"
#include "granvox/core/statistics.hpp"
#include "granvox/packing/tessellate.hpp"
#include "granvox/tensor/anisotropy.hpp"

namespace granvox {

/// What a design maximises: A_G, A_C (paper Sec. II C) or closeness to a set of C_mn.
enum class design_objective { A_G, A_C, target };

inline constexpr enum_names<design_objective, 3> design_objective_names{
    "objective",
    {{{design_objective::A_G, "A_G"},
      {design_objective::A_C, "A_C"},
      {design_objective::target, "target"}}}};

/// C_mn to reach: Voigt index pairs (m, n) from 0 and their values.
struct moduli_target {
    std::vector<std::pair<int, int>> entries;
    std::vector<double> values;
};

/// The goal of a design.
struct design_goal {
    design_objective objective = design_objective::A_G;
    moduli_target target;                ///< of objective target
    convention conv = convention::paper; ///< of A_G and A_C
    /// Only tensors whose symmetric part is positive definite score (others: -infinity). Off by
    /// default, as in the paper: most voxel packings in held walls have a C with a negative
    /// eigenvalue (the walls stabilise them), so this leaves few. Note A_G = G_AC / G_DC grows
    /// without bound as G_DC falls to 0+, which mixing voxels of G_DC < 0 (about a quarter of
    /// a library) with the rest reaches: the largest A_G is found there.
    bool positive_definite = false;
};

/// Throws std::invalid_argument unless t names at least one C_mn, each once, with m, n below
/// the Voigt size of dimension D, and not every value is zero.
template <int D>
void check_target(const moduli_target& t) {
    if (t.entries.empty() || t.entries.size() != t.values.size())
        throw std::invalid_argument("a target names at least one C_mn and one value for each");
    double norm = 0;
    for (std::size_t k = 0; k < t.entries.size(); ++k) {
        const auto [m, n] = t.entries[k];
        if (m < 0 || n < 0 || m >= voigt_size<D> || n >= voigt_size<D>)
            throw std::invalid_argument(
                "a target entry C_" + std::to_string(m + 1) + std::to_string(n + 1) +
                " is outside the " + std::to_string(voigt_size<D>) + " x " +
                std::to_string(voigt_size<D>) + " Voigt matrix of " + std::to_string(D) + "D");
        for (std::size_t l = 0; l < k; ++l)
            if (t.entries[l] == t.entries[k])
                throw std::invalid_argument("a target names C_" + std::to_string(m + 1) +
                                            std::to_string(n + 1) + " twice");
        if (!std::isfinite(t.values[k]))
            throw std::invalid_argument("a target value is not finite");
        norm += t.values[k] * t.values[k];
    }
    if (!(norm > 0))
        throw std::invalid_argument("a target of zeros has no scale to measure a distance by");
}

/// The score of C under goal g (larger is better): A_G, or A_C, of its symmetric part (-infinity
/// where the measure is undefined: G_DC <= 0, or B_DC <= 0 too for A_C); for a target, minus
/// the relative distance sqrt(sum (C_mn - t_mn)^2 / sum t_mn^2) over its entries. With
/// g.positive_definite, -infinity unless the symmetric part of C is positive definite.
template <int D, class T>
double design_score(const voigt_matrix<D, T>& C, const design_goal& g) {
    constexpr double worst = -std::numeric_limits<double>::infinity();
    const voigt_matrix<D, T> sym = (C + C.transpose()) / T(2);
    if (g.positive_definite &&
        !(Eigen::SelfAdjointEigenSolver<voigt_matrix<D, T>>(sym, Eigen::EigenvaluesOnly)
              .eigenvalues()[0] > T(0)))
        return worst;
    if (g.objective == design_objective::target) {
        check_target<D>(g.target);
        double d = 0, t = 0;
        for (std::size_t k = 0; k < g.target.entries.size(); ++k) {
            const auto [m, n] = g.target.entries[k];
            const double v = g.target.values[k];
            d += (double(C(m, n)) - v) * (double(C(m, n)) - v);
            t += v * v;
        }
        return std::isfinite(d) ? -std::sqrt(d / t) : worst;
    }
    const auto a = anisotropy<D, T>(sym, g.conv);
    // (NaN where undefined: set_ratios, tensor/anisotropy.hpp)
    const double v = g.objective == design_objective::A_G ? double(a.A_G) : double(a.A_C);
    return std::isfinite(v) ? v : worst;
}

/// Settings of design_search().
template <class T = double>
struct design_params {
    int n = 2; ///< voxels per side
    design_goal goal;
    /// The surrogate search: cheap, so large.
    genetic_params surrogate{.population = 64, .generations = 100};
    /// The refinement on full simulations.
    genetic_params refine{.population = 16, .generations = 15};
    /// Every assignment is simulated, and the stages below skipped, when there are at most this
    /// many (usable packings ^ voxels): the true optimum. 0: never.
    long exhaustive = 10000;
    int candidates = 8;           ///< distinct voxel sets (and homogeneous ones) handed on (>= 1)
    int sample = 32;              ///< random assignments simulated to measure the surrogate (>= 0)
    std::uint64_t seed = 0;       ///< of both searches (their own seeds are ignored) and the sample
    tessellation_settings<T> sim; ///< how a tessellation is simulated and measured
};

/// One assignment: its library packing per voxel (voxel index sum_a c_a n^a), the surrogate's C
/// and score and, once simulated, the tessellation's.
template <int D, class T = double>
struct design_candidate {
    std::vector<int> assign;
    voigt_matrix<D, T> C_ref = voigt_matrix<D, T>::Zero();       ///< mean of the voxels' C
    double surrogate = std::numeric_limits<double>::quiet_NaN(); ///< score of C_ref
    bool simulated = false;
    voigt_matrix<D, T> C_tess = voigt_matrix<D, T>::Zero(); ///< simulated: the tessellation's C
    /// Score of C_tess; -infinity when unjammed or not relaxed; NaN when not simulated.
    double truth = std::numeric_limits<double>::quiet_NaN();
    bool relaxed = false;
    std::optional<std::string> unjammed; ///< why, if it is (the stated test, unjammed())
    double seconds = 0;                  ///< of its simulation
};

/// How far the surrogate is from the truth over a set of simulated assignments: Spearman's rank
/// correlation of their scores and the relative errors of C and of the score, over the jammed,
/// relaxed ones whose both scores are finite (`compared`).
struct surrogate_accuracy {
    int simulated = 0, unjammed = 0, unrelaxed = 0, compared = 0;
    double rank_correlation = std::numeric_limits<double>::quiet_NaN();
    double median_C_error = std::numeric_limits<double>::quiet_NaN(); ///< |C_tess - C_ref|/|C_ref|
    double max_C_error = std::numeric_limits<double>::quiet_NaN();
    double median_score_error = std::numeric_limits<double>::quiet_NaN(); ///< |t - s| / |t|
};

/// What design_search() found.
template <int D, class T = double>
struct design_report {
    int library = 0;         ///< packings in the library
    std::vector<int> usable; ///< those jammed alone in their voxel: the search's alleles
    std::vector<voigt_matrix<D, T>> voxel_C;       ///< each library packing's C alone (scaled)
    design_candidate<D, T> best;                   ///< the best simulated design
    design_candidate<D, T> best_homogeneous;       ///< the best simulated homogeneous tessellation
    design_candidate<D, T> best_surrogate;         ///< the surrogate's own best, simulated
    std::vector<design_candidate<D, T>> simulated; ///< every simulated assignment, best first
    surrogate_accuracy sample;                     ///< over the random sample
    surrogate_accuracy candidates; ///< over the assignments the refinement simulated
    double space = 0;              ///< assignments there are: usable packings ^ voxels
    bool exhaustive = false;       ///< every one was simulated (design_params::exhaustive)
    long surrogate_evaluations = 0, simulations = 0, unjammed = 0, unrelaxed = 0;
    int surrogate_generations = 0, refine_generations = 0;
    double seconds_library = 0, seconds_surrogate = 0, seconds_homogeneous = 0, seconds_sample = 0,
           seconds_refine = 0, seconds_exhaustive = 0;
};

/// Where a search is, for a progress display: the stage ("library", then "exhaustive", or
/// "surrogate", "homogeneous", "sample", "refine", in that order), its step out of steps, the
/// best score so far (NaN if none; the surrogate's in stage "surrogate", a simulated
/// tessellation's in the others) and the assignments evaluated in that stage.
struct design_progress {
    std::string_view stage;
    long step = 0, steps = 0;
    double best = std::numeric_limits<double>::quiet_NaN();
    long evaluations = 0;
};

namespace detail {

/// Accuracy of the surrogate over the simulated candidates cs.
template <int D, class T>
surrogate_accuracy accuracy_of(const std::vector<const design_candidate<D, T>*>& cs) {
    surrogate_accuracy a;
    std::vector<double> s, t, ec, es;
    for (const auto* c : cs) {
        ++a.simulated;
        if (c->unjammed)
            ++a.unjammed;
        else if (!c->relaxed)
            ++a.unrelaxed;
        else if (std::isfinite(c->surrogate) && std::isfinite(c->truth)) {
            s.push_back(c->surrogate);
            t.push_back(c->truth);
            ec.push_back(double(relative_difference(c->C_tess, c->C_ref)));
            if (c->truth != 0) // (a target met exactly has no relative error)
                es.push_back(std::abs(c->truth - c->surrogate) / std::abs(c->truth));
        }
    }
    a.compared = int(s.size());
    a.rank_correlation = rank_correlation(s, t);
    a.median_C_error = median(ec);
    a.max_C_error = ec.empty() ? std::numeric_limits<double>::quiet_NaN()
                               : *std::max_element(ec.begin(), ec.end());
    a.median_score_error = median(es);
    return a;
}

} // namespace detail

/// Searches the assignments of `library` packings to an n^D tessellation for prm.goal (the
/// steps in the file comment; every assignment simulated where there are at most
/// prm.exhaustive). progress, if set, is called as the search goes. Throws
/// std::invalid_argument on bad settings, an empty library, packings of different voxel shapes,
/// a library whose every packing is unjammed in its voxel, or when no simulated tessellation
/// scores (every one unjammed or unrelaxed, or, with goal.positive_definite, none positive
/// definite).
template <int D, class T>
design_report<D, T>
design_search(std::vector<voxel_packing<D, T>> library, const design_params<T>& prm,
              const std::function<void(const design_progress&)>& progress = {}) {
    using clock = std::chrono::steady_clock;
    if (prm.n < 1 || prm.candidates < 1 || prm.sample < 0 || prm.exhaustive < 0)
        throw std::invalid_argument("design: n >= 1, candidates >= 1, sample >= 0, "
                                    "exhaustive >= 0");
    if (library.empty())
        throw std::invalid_argument("design: the library holds no packing");
    if (prm.goal.objective == design_objective::target)
        check_target<D>(prm.goal.target);
    auto report = [&](const design_progress& p) {
        if (progress)
            progress(p);
    };
    design_report<D, T> out;
    out.library = int(library.size());

    // 1. One voxel for every packing; each measured alone.
    auto t0 = clock::now();
    library = scaled_library(std::move(library));
    const mat<D, T> h = library.front().h;
    elastic::measure_params<T> voxel_prm = prm.sim.measure; // as simulate_tessellation does
    voxel_prm.finite.relax = prm.sim.relax;
    for (std::size_t k = 0; k < library.size(); ++k) {
        const auto m = measure_voxel(library[k], h, voxel_prm, prm.sim.form);
        out.voxel_C.push_back(m.C());
        if (!unjammed(m))
            out.usable.push_back(int(k));
        report({"library", long(k + 1), long(library.size())});
    }
    if (out.usable.empty())
        throw std::invalid_argument("design: every packing of the library is unjammed alone in "
                                    "its voxel");
    out.seconds_library = seconds_since(t0);
    const int cells = lattice_cells<D>(prm.n);
    const int alleles = int(out.usable.size());
    auto assignment = [&](const std::vector<int>& genes) {
        std::vector<int> a(genes.size());
        for (std::size_t c = 0; c < genes.size(); ++c)
            a[c] = out.usable[std::size_t(genes[c])];
        return a;
    };
    auto reference = [&](const std::vector<int>& assign) {
        voigt_matrix<D, T> mean = voigt_matrix<D, T>::Zero();
        for (const int k : assign)
            mean += out.voxel_C[std::size_t(k)] / T(assign.size());
        return mean;
    };
    std::map<std::vector<int>, design_candidate<D, T>> sims; // by genes
    auto simulate = [&](const std::vector<int>& genes) -> const design_candidate<D, T>& {
        auto it = sims.find(genes);
        if (it != sims.end())
            return it->second;
        const auto t1 = clock::now();
        design_candidate<D, T> c;
        c.assign = assignment(genes);
        c.C_ref = reference(c.assign);
        c.surrogate = design_score<D, T>(c.C_ref, prm.goal);
        const auto s = simulate_tessellation(library, c.assign, prm.n, prm.sim);
        c.simulated = true;
        c.C_tess = s.m.C();
        c.relaxed = s.relaxation.converged();
        c.unjammed = s.unjammed;
        c.truth = c.relaxed && !c.unjammed ? design_score<D, T>(c.C_tess, prm.goal)
                                           : -std::numeric_limits<double>::infinity();
        c.seconds = seconds_since(t1);
        ++out.simulations;
        out.unjammed += c.unjammed ? 1 : 0;
        out.unrelaxed += !c.unjammed && !c.relaxed ? 1 : 0;
        return sims.emplace(genes, std::move(c)).first->second;
    };
    auto homogeneous = [&](int allele) { return std::vector<int>(std::size_t(cells), allele); };

    // The usable voxels by score, best first: the homogeneous assignments in order.
    auto by_score = std::vector<int>(std::size_t(alleles));
    std::iota(by_score.begin(), by_score.end(), 0);
    std::vector<double> voxel_score;
    for (const int k : out.usable)
        voxel_score.push_back(design_score<D, T>(out.voxel_C[std::size_t(k)], prm.goal));
    std::stable_sort(by_score.begin(), by_score.end(), [&](int a, int b) {
        return voxel_score[std::size_t(a)] > voxel_score[std::size_t(b)];
    });
    const int top = std::min(prm.candidates, alleles);
    out.space = std::pow(double(alleles), double(cells));
    // The best simulated of out.simulated, sorted; refused when none scores.
    auto finish = [&] {
        for (auto& [g, c] : sims)
            out.simulated.push_back(c);
        std::stable_sort(out.simulated.begin(), out.simulated.end(),
                         [](const auto& a, const auto& b) { return a.truth > b.truth; });
        out.best = out.simulated.front();
        if (!std::isfinite(out.best.truth))
            throw std::invalid_argument(
                "design: no simulated tessellation scores (" + std::to_string(out.simulations) +
                " simulated: " + std::to_string(out.unjammed) + " unjammed, " +
                std::to_string(out.unrelaxed) + " unrelaxed" +
                (prm.goal.positive_definite ? ", the rest not positive definite)"
                                            : ", the rest with the measure undefined)"));
    };

    // Every assignment, where there are few enough: the true optimum.
    if (out.space <= double(prm.exhaustive)) {
        out.exhaustive = true;
        t0 = clock::now();
        const long total = std::lround(out.space);
        std::vector<int> genes(std::size_t(cells), 0), best_homogeneous, best_surrogate;
        std::vector<const design_candidate<D, T>*> all;
        double best = std::numeric_limits<double>::quiet_NaN();
        for (long code = 0; code < total; ++code) {
            long rest = code;
            for (int c = 0; c < cells; ++c, rest /= alleles)
                genes[std::size_t(c)] = int(rest % alleles);
            const auto& c = simulate(genes);
            all.push_back(&c);
            if (!(c.truth <= best))
                best = c.truth;
            if (std::count(genes.begin(), genes.end(), genes[0]) == cells &&
                (best_homogeneous.empty() || c.truth > sims.at(best_homogeneous).truth))
                best_homogeneous = genes;
            if (best_surrogate.empty() || c.surrogate > sims.at(best_surrogate).surrogate)
                best_surrogate = genes;
            report({"exhaustive", code + 1, total, best, code + 1});
        }
        out.seconds_exhaustive = seconds_since(t0);
        out.sample = detail::accuracy_of<D, T>(all);
        // (out.candidates stays empty: no refinement ran)
        out.best_homogeneous = sims.at(best_homogeneous);
        out.best_surrogate = sims.at(best_surrogate);
        out.surrogate_evaluations = total;
        finish();
        return out;
    }

    // 2. The surrogate search, from the best homogeneous assignments.
    t0 = clock::now();
    std::vector<std::vector<int>> seeds;
    for (int i = 0; i < top; ++i)
        seeds.push_back(homogeneous(by_score[std::size_t(i)]));
    genetic_params gs = prm.surrogate;
    gs.seed = prm.seed * 3 + 0;
    const genetic_result sur = evolve(
        cells, alleles, gs, seeds,
        [&](const std::vector<int>& g) {
            return design_score<D, T>(reference(assignment(g)), prm.goal);
        },
        [&](int gen, int gens, double best, long evals) {
            report({"surrogate", gen, gens, best, evals});
        });
    out.surrogate_evaluations = long(sur.evaluated.size());
    out.surrogate_generations = sur.generations;
    out.seconds_surrogate = seconds_since(t0);

    // 3. The best homogeneous tessellations, simulated.
    t0 = clock::now();
    std::vector<int> best_homogeneous;
    for (int i = 0; i < top; ++i) {
        const auto g = homogeneous(by_score[std::size_t(i)]);
        const auto& c = simulate(g);
        if (best_homogeneous.empty() || c.truth > sims.at(best_homogeneous).truth)
            best_homogeneous = g;
        report({"homogeneous", i + 1, top, sims.at(best_homogeneous).truth, i + 1});
    }
    out.seconds_homogeneous = seconds_since(t0);

    // 4. The surrogate against the truth on random assignments.
    t0 = clock::now();
    std::mt19937_64 rng(prm.seed * 3 + 2);
    boost::random::uniform_int_distribution<int> allele(0, alleles - 1);
    std::vector<const design_candidate<D, T>*> drawn;
    std::vector<int> best_drawn;
    std::map<std::vector<int>, bool> seen; // distinct assignments (fewer if there are fewer)
    for (long tries = 0; int(seen.size()) < prm.sample && tries < 100L * prm.sample; ++tries) {
        auto g = std::vector<int>(std::size_t(cells));
        for (int& a : g)
            a = allele(rng);
        if (!seen.emplace(g, true).second)
            continue;
        drawn.push_back(&simulate(g));
        if (best_drawn.empty() || drawn.back()->truth > sims.at(best_drawn).truth)
            best_drawn = g;
        report({"sample", long(seen.size()), prm.sample});
    }
    out.sample = detail::accuracy_of<D, T>(drawn);
    out.seconds_sample = seconds_since(t0);

    // 5. The refinement: the surrogate's best distinct voxel sets (its score does not see where
    //    a voxel sits) after the best homogeneous assignment and the best one drawn (first:
    //    a population smaller than the seeds keeps them).
    std::vector<std::vector<int>> start{best_homogeneous};
    if (!best_drawn.empty())
        start.push_back(best_drawn);
    std::map<std::vector<int>, bool> sets;
    auto set_of = [](std::vector<int> g) {
        std::sort(g.begin(), g.end());
        return g;
    };
    for (const auto& g : start)
        sets.emplace(set_of(g), true);
    const std::size_t limit = start.size() + std::size_t(prm.candidates);
    for (const auto& e : sur.evaluated) {
        if (start.size() == limit)
            break;
        if (sets.emplace(set_of(e.genes), true).second)
            start.push_back(e.genes);
    }
    out.best_surrogate = simulate(sur.best().genes); // before the refinement: it competes
    t0 = clock::now();
    genetic_params gr = prm.refine;
    gr.seed = prm.seed * 3 + 1;
    const genetic_result ref = evolve(
        cells, alleles, gr, start, [&](const std::vector<int>& g) { return simulate(g).truth; },
        [&](int gen, int gens, double best, long evals) {
            report({"refine", gen, gens, best, evals});
        });
    out.refine_generations = ref.generations;
    out.seconds_refine = seconds_since(t0);
    out.best_homogeneous = sims.at(best_homogeneous);
    std::vector<const design_candidate<D, T>*> near;
    for (const auto& e : ref.evaluated)
        near.push_back(&sims.at(e.genes));
    out.candidates = detail::accuracy_of<D, T>(near);

    finish(); // the best simulated (the refinement keeps it as well)
    return out;
}

} // namespace granvox
