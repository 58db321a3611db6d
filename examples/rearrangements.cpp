/// @file rearrangements.cpp  How far a packing can be pushed before its contacts change, and how
/// that distance shrinks with the number of grains (the paper's Sec. III A, Fig. 3b,c).
///
/// What it does, in 2D or 3D from one template:
///  1. for each N and seed, jam N bidisperse grains at the pressure PT (fast protocol, damped
///     Newton to a max force of 1e-14) in a periodic cube (pbc) or a cubic voxel with fixed walls
///     (fix);
///  2. the compression test (packing/rearrangements.hpp: compression_test): from that state,
///     compress to PT + dp for 100 increments dp log-spaced from 1e-8 to 1e-1, each from the
///     jammed state, and keep the first dp whose contacts differ from the jammed ones: dp_b;
///  3. the shear test (shear_test): simple shear xy by gamma, relaxed, doubled from 1e-8 until
///     the contacts change, then bisected to a relative 1e-3: dgamma_b;
///  4. over all packings, the least-squares slopes of log10 dp_b and log10 dgamma_b against
///     log10 N with their standard errors (the paper: -2 and -1).
///
/// A contact is a pair whose overlap exceeds 1e-12 (rearrangement_params::threshold; docs/
/// PHYSICS.md section 4.5 says why, and the tests show the answer does not depend on it). One
/// CSV line per packing on stdout, the fits on stderr.
///
/// usage: rearrangements DIM [BOUNDARY=pbc] [PT=1e-7] [SEEDS=3] [N ...=16 32 64]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "granvox/core/allocator.hpp"
#include "granvox/core/clock.hpp"
#include "granvox/packing/rearrangements.hpp"
#include "granvox/packing/voxel_start.hpp"
#include "granvox/scene/periodic_scene.hpp"
#include "granvox/scene/walled_scene.hpp"

namespace {

using namespace granvox;

struct options {
    std::string boundary = "pbc";
    double pt = 1e-7;
    int seeds = 3;
    std::vector<int> n{16, 32, 64};
};

/// The least-squares slope of y against x and its standard error.
struct slope_fit {
    double slope = std::nan(""), error = std::nan("");
};

slope_fit fit(const std::vector<double>& x, const std::vector<double>& y) {
    const std::size_t m = x.size();
    slope_fit f;
    if (m < 3)
        return f;
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < m; ++k) {
        mx += x[k] / double(m);
        my += y[k] / double(m);
    }
    double sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < m; ++k) {
        sxx += (x[k] - mx) * (x[k] - mx);
        sxy += (x[k] - mx) * (y[k] - my);
    }
    if (!(sxx > 0))
        return f;
    f.slope = sxy / sxx;
    double rss = 0;
    for (std::size_t k = 0; k < m; ++k) {
        const double r = y[k] - my - f.slope * (x[k] - mx);
        rss += r * r;
    }
    f.error = std::sqrt(rss / double(m - 2) / sxx);
    return f;
}

/// One jammed packing of n grains (seed), in the boundary asked for, and its two tests.
template <class Scene>
int one(Scene s, Eigen::VectorXd x, const options& o, int n, int seed, std::vector<double>& ln,
        std::vector<double>& ldp, std::vector<double>& lng, std::vector<double>& ldg) {
    constexpr int D = Scene::dim;
    // 1. Jam: the fast protocol grows the packing to PT, damped Newton relaxes every step.
    jamming_params<double> jp;
    jp.protocol = jamming_protocol::fast;
    jp.minimiser.which = minimize::method::newton;
    jp.target_pressure = o.pt;
    const auto jr = jam(s, x, jp);
    if (!jr.converged) {
        std::fprintf(stderr, "rearrangements: N = %d seed %d did not jam: %s\n", n, seed,
                     jr.diagnosis.c_str());
        return 1;
    }
    // 2., 3. The tests, with the paper's increments and a 1e-3 bisection (the defaults).
    const auto t0 = std::chrono::steady_clock::now();
    const rearrangement_params<double> prm;
    const auto c = compression_test(s, x, prm);
    const auto sh = shear_test(s, x, prm);
    if (!c.ok || !sh.ok) {
        std::fprintf(stderr, "rearrangements: N = %d seed %d: %s%s\n", n, seed, c.diagnosis.c_str(),
                     sh.diagnosis.c_str());
        return 1;
    }
    std::printf("%s,%d,%d,%d,%.6e,%.6e,%d,%ld,%ld,%.6e,%.6e,%ld,%ld,%.3f\n", o.boundary.c_str(), D,
                n, seed, c.pressure, c.changed ? c.dp_b : std::nan(""), c.increment,
                long(c.changes.broken.size()), long(c.changes.made.size()),
                sh.changed ? sh.gamma_b : std::nan(""), sh.pressure_b,
                long(sh.changes.broken.size()), long(sh.changes.made.size()), seconds_since(t0));
    std::fflush(stdout);
    // 4. Collected for the fits (a packing with no change in range is left out).
    if (c.changed) {
        ln.push_back(std::log10(double(n)));
        ldp.push_back(std::log10(c.dp_b));
    }
    if (sh.changed) {
        lng.push_back(std::log10(double(n)));
        ldg.push_back(std::log10(sh.gamma_b));
    }
    return 0;
}

template <int D>
int run(const options& o) {
    std::printf("boundary,D,N,seed,pressure,dp_b,increment,compress_broken,compress_made,"
                "dgamma_b,pressure_at_dgamma_b,shear_broken,shear_made,seconds\n");
    std::vector<double> ln, ldp, lng, ldg;
    int failed = 0;
    for (const int n : o.n)
        for (int seed = 1; seed <= o.seeds; ++seed) {
            const auto radius = bidisperse_radii<double>(n);
            if (o.boundary == "pbc") {
                const auto box = cube_for_fraction<D, double>(radius, 0.3);
                failed += one(periodic_scene<D, harmonic, double>(box, radius),
                              random_positions<D, double>(box, n, std::uint64_t(seed)), o, n, seed,
                              ln, ldp, lng, ldg);
            } else {
                auto [s, x] = voxel_start<fixed_scene<D>>(radius, 0.3, mat<D, double>::Identity(),
                                                          std::uint64_t(seed));
                failed += one(s, x, o, n, seed, ln, ldp, lng, ldg);
            }
        }
    const slope_fit fp = fit(ln, ldp), fg = fit(lng, ldg);
    std::fprintf(stderr,
                 "rearrangements: %dD %s, p_t = %g, %zu + %zu packings with a change (%d failed): "
                 "dp_b ~ N^(%.2f +- %.2f), dgamma_b ~ N^(%.2f +- %.2f) (the paper: -2 and -1)\n",
                 D, o.boundary.c_str(), o.pt, ldp.size(), ldg.size(), failed, fp.slope, fp.error,
                 fg.slope, fg.error);
    return failed > 0 ? 1 : 0;
}

} // namespace

int main(int argc, char** argv) {
    granvox::keep_freed_memory();
    options o;
    const int dim = argc > 1 ? std::atoi(argv[1]) : 0;
    if (argc > 2)
        o.boundary = argv[2];
    if (argc > 3)
        o.pt = std::atof(argv[3]);
    if (argc > 4)
        o.seeds = std::atoi(argv[4]);
    if (argc > 5) {
        o.n.clear();
        for (int k = 5; k < argc; ++k)
            o.n.push_back(std::atoi(argv[k]));
    }
    bool sizes_ok = !o.n.empty();
    for (const int n : o.n)
        sizes_ok = sizes_ok && n >= 2 && n % 2 == 0;
    if ((dim != 2 && dim != 3) || (o.boundary != "pbc" && o.boundary != "fix") || !(o.pt > 0) ||
        o.seeds < 1 || !sizes_ok) {
        std::fprintf(stderr, "usage: rearrangements DIM(2|3) [BOUNDARY=pbc|fix] [PT=1e-7] "
                             "[SEEDS=3] [N ...=16 32 64] (N even)\n");
        return 2;
    }
    return dim == 2 ? run<2>(o) : run<3>(o);
}
