/// @file design.bench.cpp  The evaluation of a design's assignments, speed against error: the full
/// simulation (simulate_tessellation: assembled, damped Newton, sparse linear response) against
/// the condensed routes (packing/condensed_tessellation.hpp): Newton on the elimination
/// (`exact`) and the super-elements at the library states (`reference`), and the surrogates'
/// ranking of the assignments (Spearman of the score of A_G against the simulated one: the
/// reference route, and the mean of the voxels' C that design_search ranks by).
///
/// usage: bench_design [COUNT=400] [N_I=12] [PN2=1]
///   Libraries of FIX cubic voxels of N_I grains at p N^2 = PN2 (fast protocol, damped Newton),
///   seeds 1, 2, ...; per case up to COUNT assignments (all of them where there are fewer, else
///   a fixed stride through them). Cases: 2D 2 x 2 with L = 4 and 3 x 3 with L = 2, exterior
///   held; 3D 2 x 2 x 2 with L = 3, exterior held and with 6 exterior vertices freed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "granvox/core/statistics.hpp"
#include "granvox/packing/condensed_tessellation.hpp"
#include "granvox/packing/design.hpp"

namespace {

using namespace granvox;

template <int D>
void run_case(int grains, double pn2, int packings, int n, int free_exterior, long count) {
    jamming_params<double> jp;
    jp.protocol = jamming_protocol::fast;
    jp.minimiser.which = minimize::method::newton;
    jp.target_pressure = pn2 / (double(grains) * double(grains));
    const auto library =
        scaled_library(jam_voxel_library<D>(grains, packings, 1, jp, mat<D, double>::Identity()));
    const int L = int(library.size());
    tessellation_settings<double> set;
    set.free_exterior = free_exterior;
    set.seed = 1;
    condensed_tessellation<D> ct(library, n, set);
    std::vector<voigt_matrix<D, double>> voxel_C;
    for (const auto& p : library)
        voxel_C.push_back(measure_voxel(p, p.h, set.measure, set.form).C());
    const int cells = lattice_cells<D>(n);
    const long total = std::lround(std::pow(double(L), double(cells)));
    const long used = std::min(total, count);
    const long stride = total <= count ? 1 : total / count;
    design_goal goal; // A_G
    double t_full = 0, t_exact = 0, t_ref = 0, worst = 0;
    long other_minimum = 0, failed = 0, compared = 0;
    std::vector<double> truth, ref, mean;
    for (long k = 0; k < used; ++k) {
        std::vector<int> a(static_cast<std::size_t>(cells));
        long rest = k * stride;
        for (int c = 0; c < cells; ++c, rest /= L)
            a[std::size_t(c)] = int(rest % L);
        auto t0 = std::chrono::steady_clock::now();
        auto sim = simulate_tessellation(library, a, n, set);
        t_full += seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        const auto ex = ct.evaluate(a);
        t_exact += seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        const auto rf = ct.evaluate(a, condensation::reference);
        t_ref += seconds_since(t0);
        if (!ex.converged) {
            ++failed;
        } else {
            const double e = sim.scene.energy(sim.x);
            if (std::abs(ex.energy - e) <= 1e-12 * std::abs(e)) {
                worst = std::max(worst, double(relative_difference(ex.C_stress, sim.m.C_stress)));
                ++compared;
            } else {
                ++other_minimum;
            }
        }
        voigt_matrix<D, double> m = voigt_matrix<D, double>::Zero();
        for (const int c : a)
            m += voxel_C[std::size_t(c)] / double(cells);
        const double t = sim.relaxation.converged() && !sim.unjammed
                             ? design_score<D, double>(sim.m.C(), goal)
                             : -std::numeric_limits<double>::infinity();
        const double s = design_score<D, double>(rf.C_stress, goal),
                     u = design_score<D, double>(m, goal);
        if (std::isfinite(t) && std::isfinite(s) && std::isfinite(u)) {
            truth.push_back(t);
            ref.push_back(s);
            mean.push_back(u);
        }
    }
    std::printf(
        "| %dD %d^%d, L = %d, %s | %ld of %ld | %.3f | %.3f | %.4f | %.1e (%ld) | %ld | %ld "
        "| %.2f | %.2f |\n",
        D, n, D, L, free_exterior ? "6 exterior freed" : "exterior held", used, total,
        1e3 * t_full / double(used), 1e3 * t_exact / double(used), 1e3 * t_ref / double(used),
        worst, compared, other_minimum, failed, rank_correlation(ref, truth),
        rank_correlation(mean, truth));
    std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv) {
    const long count = argc > 1 ? std::atol(argv[1]) : 400;
    const int grains = argc > 2 ? std::atoi(argv[2]) : 12;
    const double pn2 = argc > 3 ? std::atof(argv[3]) : 1.0;
    std::printf("# bench_design: N_i = %d, p N^2 = %g, %u hardware threads (one used)\n", grains,
                pn2, std::thread::hardware_concurrency());
    std::printf("| case | assignments | full ms | exact ms | reference ms | exact vs full: max "
                "\\|dC\\|/\\|C\\| (same minimum) | other minimum | exact gave up | Spearman A_G: "
                "reference | mean C |\n|---|---|---|---|---|---|---|---|---|---|\n");
    run_case<2>(grains, pn2, 4, 2, 0, count);
    run_case<2>(grains, pn2, 2, 3, 0, count);
    run_case<3>(grains, pn2, 3, 2, 0, count);
    run_case<3>(grains, pn2, 3, 2, 6, count);
}
