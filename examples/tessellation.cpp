/// @file tessellation.cpp  Tessellations of granular voxels (the paper's Sec. III B, Fig. 5): a
/// library of jammed voxel packings, tessellated homogeneously, in two layers and with freed
/// exterior vertices, each relaxed and its elastic tensor compared with its voxels'.
///
/// What it does, in 2D or 3D from one template:
///  1. jam SEEDS packings of N_I grains, each in its own cubic voxel with fixed walls (FIX), at
///     pressure p = PN2 / N_I^2 (fast protocol, damped Newton to a max force of 1e-14): the
///     library (packing/tessellate.hpp: voxel_packing);
///  2. for each packing k: the homogeneous 2^D tessellation, k in every voxel (the voxels share
///     their walls: boundary/wall_mesh.hpp tessellation_mesh; each voxel's grains see only their
///     own voxel's walls and grains). The exterior vertices are held, the interior one is free
///     with the FLEX shape energy of the whole mesh, and everything is relaxed to 1e-14 before C
///     is measured by linear response;
///  3. PAIRS pairs (k, l), k != l, drawn without replacement (seeded; every pair when there are
///     fewer): the layered tessellation, k below and l above (l scaled onto k's voxel: same
///     overlaps, moduli times f^-D), compared with the voxel mean (C_k + C_l) / 2
///     (tessellation_reference);
///  4. for each packing, FREE_SEEDS tessellations with FREE_EXTERIOR exterior vertices freed at
///     random as well (the paper: 6 and 10 seeds); those that unjam (packing/tessellate.hpp:
///     unjammed, the stated test) are counted and left out of the means.
///
/// One CSV line per tessellation: its kind, the library packings in it, A_G and A_C of C_tess
/// and of the reference (the voxel's C, or the voxel mean), the relative difference
/// |C_tess - C_ref| / |C_ref|, whether it relaxed to 1e-14 and whether it unjammed (the stated
/// test, packing/tessellate.hpp: unjammed), and the seconds taken to assemble, relax and measure
/// it. A summary on stderr.
///
/// usage: tessellation DIM [N_I=12] [PN2=1] [SEEDS=4] [FREE_EXTERIOR=6] [FREE_SEEDS=2] [PAIRS=3]
///   The paper's Fig. 5 at one pressure: tessellation 3 12 PN2 500 6 10 2000.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "granvox/core/allocator.hpp"
#include "granvox/core/clock.hpp"
#include "granvox/core/sample.hpp"
#include "granvox/packing/tessellate.hpp"
#include "granvox/packing/voxel_start.hpp"

namespace {

using namespace granvox;

struct options {
    int n = 12, seeds = 4, free_exterior = 6, free_seeds = 2, pairs = 3;
    double pn2 = 1;
};

template <int D>
int run(const options& o) {
    const elastic::measure_params<double> measure_prm; // linear response, stress definition
    // 1. The library: each packing jammed in its own FIX cubic voxel (packing/tessellate.hpp:
    //    jam_voxel_library).
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.minimiser.which = minimize::method::newton;
    prm.target_pressure = o.pn2 / (double(o.n) * double(o.n));
    int failed = 0;
    std::string why;
    const auto library =
        jam_voxel_library<D>(o.n, o.seeds, 1, prm, mat<D, double>::Identity(), &failed, &why);
    if (failed > 0)
        std::fprintf(stderr, "tessellation: %d seeds did not jam (the last: %s)\n", failed,
                     why.c_str());
    if (library.size() < 2) {
        std::fprintf(stderr, "tessellation: fewer than two packings jammed\n");
        return 1;
    }
    std::printf("kind,D,N_i,pN2,first,second,free_seed,A_G_tess,A_C_tess,A_G_ref,A_C_ref,"
                "C_difference,relaxed,unjammed,seconds\n");
    int count = 0, unjammed_count = 0, unrelaxed = 0;
    double worst_homogeneous = 0, seconds = 0;
    // One tessellation: assemble, free, relax, measure (timed); compare with its reference, the
    // mean C of its voxels (packing/tessellate.hpp: tessellation_reference); print.
    auto one = [&](const char* kind, const std::vector<int>& assign, int first, int second,
                   int free_seed) {
        // (packing/tessellate.hpp: simulate_tessellation, damped Newton to 1e-14, then C by
        // linear response)
        const auto t0 = std::chrono::steady_clock::now();
        tessellation_settings<double> set;
        set.free_exterior = free_seed < 0 ? 0 : o.free_exterior;
        set.seed = std::uint64_t(free_seed < 0 ? 0 : free_seed);
        const auto sim = simulate_tessellation(library, assign, 2, set);
        const auto& m = sim.m;
        const bool relaxed = sim.relaxation.converged();
        const double secs = seconds_since(t0);
        const voigt_matrix<D, double> c_ref = tessellation_reference(library, assign, measure_prm);
        const auto ref = analyse<D, double>(c_ref, measure_prm.conv);
        const bool loose = sim.unjammed.has_value();
        const double diff = relative_difference(m.C(), c_ref);
        std::printf("%s,%d,%d,%g,%d,%d,%d,%.10e,%.10e,%.10e,%.10e,%.6e,%d,%d,%.6f\n", kind, D, o.n,
                    o.pn2, first, second, free_seed, m.report.a.A_G, m.report.a.A_C, ref.a.A_G,
                    ref.a.A_C, diff, int(relaxed), int(loose), secs);
        std::fflush(stdout);
        ++count;
        seconds += secs;
        unrelaxed += !relaxed;
        if (loose)
            ++unjammed_count;
        else if (relaxed && std::string(kind) == "homogeneous")
            worst_homogeneous = std::max(worst_homogeneous, diff);
    };
    const int packings = int(library.size());
    for (int k = 0; k < packings; ++k) // 2. homogeneous, against the voxel
        one("homogeneous", tessellation_assignment<D>(tessellation_pattern::homogeneous, 2, k, k),
            k, k, -1);
    // 3. layers, against the voxel mean: ordered pairs (k, l), k != l, drawn without replacement.
    std::vector<std::pair<int, int>> pairs;
    for (int k = 0; k < packings; ++k)
        for (int l = 0; l < packings; ++l)
            if (k != l)
                pairs.emplace_back(k, l);
    for (const std::size_t j : sample_without_replacement(
             pairs.size(), std::min(pairs.size(), std::size_t(o.pairs)), 12345)) {
        const auto [lower, upper] = pairs[j];
        one("layers", tessellation_assignment<D>(tessellation_pattern::layers, 2, lower, upper),
            lower, upper, -1);
    }
    for (int k = 0; k < packings; ++k) // 4. freed exterior vertices, against the voxel
        for (int seed = 1; seed <= o.free_seeds; ++seed)
            one("free_exterior",
                tessellation_assignment<D>(tessellation_pattern::homogeneous, 2, k, k), k, k, seed);
    std::fprintf(stderr,
                 "tessellation: %dD, %d tessellations of 2^%d voxels with %d grains each, %d "
                 "unjammed, %d not relaxed to 1e-14; homogeneous |C_tess - C_vox| / |C_vox| <= "
                 "%.3e; %.2f ms each (assemble, relax, measure)\n",
                 D, count, D, o.n, unjammed_count, unrelaxed, worst_homogeneous,
                 1e3 * seconds / count);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    granvox::keep_freed_memory();
    if (argc < 2) {
        std::fprintf(stderr, "usage: tessellation DIM [N_I=12] [PN2=1] [SEEDS=4] "
                             "[FREE_EXTERIOR=6] [FREE_SEEDS=2] [PAIRS=3]\n");
        return 2;
    }
    const int dim = std::atoi(argv[1]);
    options o;
    if (argc > 2)
        o.n = std::atoi(argv[2]);
    if (argc > 3)
        o.pn2 = std::atof(argv[3]);
    if (argc > 4)
        o.seeds = std::atoi(argv[4]);
    if (argc > 5)
        o.free_exterior = std::atoi(argv[5]);
    if (argc > 6)
        o.free_seeds = std::atoi(argv[6]);
    if (argc > 7)
        o.pairs = std::atoi(argv[7]);
    if ((dim != 2 && dim != 3) || o.n < 2 || o.n % 2 || !(o.pn2 > 0) || o.seeds < 2 ||
        o.free_exterior < 0 || o.free_seeds < 0 || o.pairs < 0) {
        std::fprintf(stderr, "tessellation: need DIM 2|3, even N_I >= 2, PN2 > 0, SEEDS >= 2, "
                             "FREE_EXTERIOR >= 0, FREE_SEEDS >= 0, PAIRS >= 0\n");
        return 2;
    }
    return dim == 2 ? run<2>(o) : run<3>(o);
}
