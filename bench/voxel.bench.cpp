/// @file voxel.bench.cpp  Cost of one single-voxel packing and its elastic tensor: N grains jammed
/// in a voxel (FIX cubic, rhombohedral, triclinic; FLEX cubic with its vertices relaxed, then
/// held) at p N^2 = 1 with the fast protocol, then C by linear response and by the paper's finite
/// strain, over a few seeds. Prints the median times per stage and the largest disagreement of
/// the two methods.
///
/// usage: bench_voxel [N=12] [seeds=5] [dim=3] [minimizer=newton]   (fire2 | fire | lbfgs | newton)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "granvox/elastic/finite_strain.hpp"
#include "granvox/elastic/linear_response.hpp"
#include "granvox/packing/voxel_start.hpp"

namespace {

using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t0) {
    return std::chrono::duration<double>(clock_type::now() - t0).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

template <class Scene>
void run(const char* name, int n, int seeds, const granvox::mat<Scene::dim, double>& shape,
         granvox::minimize::method m) {
    using namespace granvox;
    constexpr int D = Scene::dim;
    std::vector<double> t_jam, t_lr, t_fs, steps, iters;
    double worst = 0;
    int failed = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
        jamming_params<double> prm;
        prm.protocol = jamming_protocol::fast;
        prm.target_pressure = 1.0 / (double(n) * n);
        prm.minimiser.which = m;
        auto [s, x] = voxel_start<Scene>(bidisperse_radii<double>(n), prm.fast_phi_start_3d, shape,
                                         std::uint64_t(seed));
        auto t0 = clock_type::now();
        const auto res = jam(s, x, prm);
        t_jam.push_back(seconds_since(t0));
        steps.push_back(double(res.steps));
        iters.push_back(double(res.minimizer_iterations));
        if (!res.converged) {
            ++failed;
            continue;
        }
        if constexpr (Scene::boundary_type::flexible)
            x = s.hold_vertices(x);
        t0 = clock_type::now();
        const auto lr = elastic::linear_response(s, x);
        t_lr.push_back(seconds_since(t0));
        elastic::finite_strain_params<double> fp; // the paper's: forward, gamma = 1e-9
        t0 = clock_type::now();
        const auto fs = elastic::finite_strain(s, x, fp);
        t_fs.push_back(seconds_since(t0));
        worst = std::max(worst, relative_difference(fs.C_stress, lr.C_stress));
    }
    std::printf(
        "%-17s %-6s D=%d N=%d seeds=%d failed=%d: jam %.4f s (%.0f steps, %.0f iterations), "
        "linear response %.5f s, finite strain %.4f s, max |C_LR - C_FS|/|C_LR| %.1e\n",
        name, std::string(minimize::method_names.name(m)).c_str(), D, n, seeds, failed,
        median(t_jam), median(steps), median(iters), median(t_lr), median(t_fs), worst);
}

} // namespace

int main(int argc, char** argv) {
    using namespace granvox;
    const int n = argc > 1 ? std::atoi(argv[1]) : 12;
    const int seeds = argc > 2 ? std::atoi(argv[2]) : 5;
    const int dim = argc > 3 ? std::atoi(argv[3]) : 3;
    minimize::method m = minimize::method::newton;
    try {
        if (argc > 4)
            m = minimize::method_names.parse(argv[4]);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "bench_voxel: %s\n", e.what());
        return 2;
    }
    if (n < 2 || n % 2 || seeds < 1 || (dim != 2 && dim != 3)) {
        std::fprintf(stderr, "usage: bench_voxel [even N >= 2] [seeds >= 1] [dim 2|3] "
                             "[minimizer]\n");
        return 2;
    }
    if (dim == 3) {
        run<fixed_scene<3>>("FIX cubic", n, seeds, mat<3, double>::Identity(), m);
        run<fixed_scene<3>>("FIX rhombohedral", n, seeds,
                            voxel_cell<3, double>(voxel_angles<3>(voxel_shape::rhombohedral)), m);
        run<fixed_scene<3>>("FIX triclinic", n, seeds,
                            voxel_cell<3, double>(voxel_angles<3>(voxel_shape::triclinic)), m);
        run<flexible_scene<3>>("FLEX cubic", n, seeds, mat<3, double>::Identity(), m);
    } else {
        run<fixed_scene<2>>("FIX square", n, seeds, mat<2, double>::Identity(), m);
        run<fixed_scene<2>>("FIX 70 degrees", n, seeds, voxel_cell<2, double>({70.0}), m);
        run<flexible_scene<2>>("FLEX square", n, seeds, mat<2, double>::Identity(), m);
    }
    return 0;
}
