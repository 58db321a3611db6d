/// @file design.cpp  Designed tessellations (the paper's proposed future work, Sec. IV): which
/// assignment of a library's voxel packings to the voxels of a 2^D tessellation gives the
/// largest shear anisotropy A_G (or A_C), and how much better is it than the best homogeneous
/// tessellation of the same library?
///
/// What it does, in 2D or 3D from one template:
///  1. the library: SEEDS packings of N_I grains at each of the paper's three pressures
///     pN^2 = 10^-0.25, 1, 10^0.25, each jammed alone in a FIX unit voxel (fast protocol, damped
///     Newton to 1e-14; packing/tessellate.hpp: jam_voxel_library);
///  2. the search (packing/design.hpp: design_search): where the library's assignments number
///     at most EXHAUSTIVE, every one is simulated (the true optimum); otherwise a genetic
///     algorithm ranks assignments by
///     the surrogate (the score of the voxels' mean C), the best homogeneous tessellations are
///     simulated (assembled, interior vertices and FREE_EXTERIOR exterior ones free, relaxed to
///     1e-14, C by linear response, tested for unjamming), a random sample measures the
///     surrogate against the truth, and a second genetic algorithm refines on full simulations;
///  3. the report: the best design against the best homogeneous tessellation, the surrogate's
///     accuracy (Spearman's rank correlation of the scores, the relative error of C) on the
///     sample and near the optimum, and the counts and times.
///
/// One CSV line per simulated assignment (its score by simulation and by surrogate, relaxed,
/// unjammed, the assignment), best first; the summary on stderr.
///
/// usage: design DIM [N_I=12] [SEEDS=4] [OBJECTIVE=A_G] [FREE_EXTERIOR=0] [GENERATIONS=15]
///        [POSITIVE_DEFINITE=0] [EXHAUSTIVE=10000]
///   OBJECTIVE: A_G or A_C; POSITIVE_DEFINITE 1: only tessellations whose C is positive definite
///   score (packing/design.hpp: design_goal). The paper's library: design 3 12 500.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "granvox/core/allocator.hpp"
#include "granvox/packing/design.hpp"

namespace {

using namespace granvox;

struct options {
    int n = 12, seeds = 4, free_exterior = 0, generations = 15;
    bool positive_definite = false;
    std::string objective = "A_G";
    long exhaustive = design_params<double>{}.exhaustive;
};

template <int D>
int run(const options& o) {
    // 1. The library at the paper's three pressures.
    std::vector<voxel_packing<D>> library;
    int failed = 0;
    std::string why;
    const double pressures[] = {0.5623413252, 1.0, 1.7782794100};
    for (int k = 0; k < 3; ++k) {
        const double pn2 = pressures[k];
        jamming_params<double> prm;
        prm.protocol = jamming_protocol::fast;
        prm.minimiser.which = minimize::method::newton;
        prm.target_pressure = pn2 / (double(o.n) * double(o.n));
        const auto part =
            jam_voxel_library<D>(o.n, o.seeds, std::uint64_t(k) * std::uint64_t(o.seeds) + 1, prm,
                                 mat<D, double>::Identity(), &failed, &why);
        library.insert(library.end(), part.begin(), part.end());
    }
    if (failed > 0)
        std::fprintf(stderr, "design: %d seeds did not jam (the last: %s)\n", failed, why.c_str());

    // 2. The search, the interior vertex (and FREE_EXTERIOR exterior ones) free.
    design_params<double> prm;
    prm.goal.objective = design_objective_names.parse(o.objective);
    prm.goal.positive_definite = o.positive_definite;
    prm.refine.generations = o.generations;
    prm.sim.free_exterior = o.free_exterior;
    prm.sim.seed = 1;
    prm.exhaustive = o.exhaustive;
    const auto r = design_search(library, prm);

    // 3. The report.
    std::printf("rank,D,score,surrogate,relaxed,unjammed,assignment\n");
    for (std::size_t k = 0; k < r.simulated.size(); ++k) {
        const auto& c = r.simulated[k];
        std::printf("%zu,%d,%.10e,%.10e,%d,%d,", k, D, c.truth, c.surrogate, int(c.relaxed),
                    int(c.unjammed.has_value()));
        for (std::size_t v = 0; v < c.assign.size(); ++v)
            std::printf("%s%d", v ? " " : "", c.assign[v]);
        std::printf("\n");
    }
    std::fprintf(stderr,
                 "design: %dD, library of %d packings (%zu jammed alone), objective %s%s, %d free "
                 "exterior vertices\n"
                 "design: best %s %.6g (assignment of %zu voxels), best homogeneous %.6g, "
                 "surrogate's own best %.6g\n"
                 "design: surrogate vs simulation: rank correlation %.4f on %d random "
                 "assignments (median |C_tess - C_ref|/|C_ref| %.3e), %.4f on %d near the "
                 "optimum\n"
                 "design: %ld surrogate evaluations in %.3f s, %ld simulations (%ld unjammed, "
                 "%ld not relaxed) in %.2f s, %s search of %.4g assignments\n",
                 D, r.library, r.usable.size(), o.objective.c_str(),
                 o.positive_definite ? " (positive definite C only)" : "", o.free_exterior,
                 o.objective.c_str(), r.best.truth, r.best.assign.size(), r.best_homogeneous.truth,
                 r.best_surrogate.truth, r.sample.rank_correlation, r.sample.compared,
                 r.sample.median_C_error, r.candidates.rank_correlation, r.candidates.compared,
                 r.surrogate_evaluations, r.seconds_surrogate, r.simulations, r.unjammed,
                 r.unrelaxed,
                 r.seconds_homogeneous + r.seconds_sample + r.seconds_refine + r.seconds_exhaustive,
                 r.exhaustive ? "an exhaustive" : "a genetic", r.space);
    return r.best.truth >= r.best_homogeneous.truth ? 0 : 1;
}

} // namespace

int main(int argc, char** argv) {
    granvox::keep_freed_memory();
    const char* usage = "usage: design DIM [N_I=12] [SEEDS=4] [OBJECTIVE=A_G|A_C] "
                        "[FREE_EXTERIOR=0] [GENERATIONS=15] [POSITIVE_DEFINITE=0] "
                        "[EXHAUSTIVE=10000]\n";
    if (argc < 2) {
        std::fprintf(stderr, "%s", usage);
        return 2;
    }
    const int dim = std::atoi(argv[1]);
    options o;
    if (argc > 2)
        o.n = std::atoi(argv[2]);
    if (argc > 3)
        o.seeds = std::atoi(argv[3]);
    if (argc > 4)
        o.objective = argv[4];
    if (argc > 5)
        o.free_exterior = std::atoi(argv[5]);
    if (argc > 6)
        o.generations = std::atoi(argv[6]);
    if (argc > 7)
        o.positive_definite = std::atoi(argv[7]) != 0;
    if (argc > 8)
        o.exhaustive = std::atol(argv[8]);
    if ((dim != 2 && dim != 3) || o.n < 2 || o.seeds < 1 || o.free_exterior < 0 ||
        o.generations < 0 || o.exhaustive < 0 || (o.objective != "A_G" && o.objective != "A_C")) {
        std::fprintf(stderr,
                     "design: need DIM 2 or 3, N_I >= 2, SEEDS >= 1, OBJECTIVE A_G or "
                     "A_C, FREE_EXTERIOR >= 0, GENERATIONS >= 0, EXHAUSTIVE >= 0\n%s",
                     usage);
        return 2;
    }
    try {
        return dim == 2 ? run<2>(o) : run<3>(o);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "design: %s\n", e.what());
        return 2;
    }
}
