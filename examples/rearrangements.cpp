/// @file rearrangements.cpp  How far a packing can be pushed before its contacts change, how
/// that distance shrinks with the number of grains, and how tessellating delays it (the paper's
/// Sec. III A, Fig. 3b,c).
///
/// What it does, in 2D or 3D from one template:
///  1. for each N and seed, jam N bidisperse grains at the pressure PT (fast protocol, damped
///     Newton to a max force of 1e-14) in a periodic cube (pbc) or a cubic voxel with fixed walls
///     (fix); or (tess) jam 2^D different voxels of N grains each and tessellate them 2 x 2 (x 2),
///     exterior vertices held and the interior ones free, relaxed (tess-held: every vertex held,
///     so that the voxels are independent);
///  2. the compression test (packing/rearrangements.hpp: compression_test): from that state,
///     compress to PT + dp for 100 increments dp log-spaced from 1e-8 to 1e-1, each from the
///     jammed state, and keep the first dp whose contacts differ from the jammed ones: dp_b;
///  3. the shear test (shear_test): simple shear xy by gamma, relaxed, doubled from 1e-8 until
///     the contacts change, then bisected to a relative 1e-3: dgamma_b. Twice: at fixed volume
///     (the paper's simple shear; near jamming it can unjam an anisotropic packing, and the
///     pressure at dgamma_b says so) and quasi-statically with the pressure held at PT;
///  4. over all packings, the least-squares slopes of log10 dp_b and log10 dgamma_b against
///     log10 N (N the total number of grains) with their standard errors (the paper: -2, -1).
///
/// A contact is a pair whose overlap exceeds 1e-12 (rearrangement_params::threshold; docs/
/// PHYSICS.md section 4.5 says why, and measures how the answers move with it: not between
/// 1e-13 and 1e-12 but for 2 of 64 shears, in a quarter of them at 1e-11).
/// One CSV line per packing on stdout (NaN for a test that did not finish, its reason on
/// stderr), the fits on stderr; tools/rearrangement_figures.sh runs the
/// paper's sizes and plots them.
///
/// usage: rearrangements DIM [BOUNDARY=pbc|fix|tess|tess-held] [PT=1e-7] [SEEDS=3] [N ...=16 32 64]
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <string>
#include <vector>

#include "granvox/core/allocator.hpp"
#include "granvox/core/clock.hpp"
#include "granvox/packing/rearrangements.hpp"
#include "granvox/packing/tessellate.hpp"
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

/// Per test, log10 N and log10 of the first change, for the fits.
struct samples {
    std::vector<double> n, value;
    void add(bool changed, int grains, double v) {
        if (changed) { // a packing with no change in range is left out
            n.push_back(std::log10(double(grains)));
            value.push_back(std::log10(v));
        }
    }
};

/// The three tests of a relaxed scene s at x (voxels of it: 1 or 2^D), every state relaxed by
/// `relax`, one CSV line.
template <class Scene>
int tests(Scene& s, const Eigen::VectorXd& x, const options& o, int voxels, int seed,
          const minimize::choice<double>& relax, std::array<samples, 3>& fits) {
    constexpr int D = Scene::dim;
    const int n = int(s.size());
    // 2., 3. The tests, with the paper's increments and a 1e-3 bisection (the defaults).
    const auto t0 = std::chrono::steady_clock::now();
    rearrangement_params<double> prm;
    prm.relax = relax;
    const auto c = compression_test(s, x, prm);
    const auto sv = shear_test(s, x, prm);
    prm.hold_pressure = true;
    const auto sp = shear_test(s, x, prm);
    // A test that did not finish (a relaxation stalled) is written as NaN and left out of its
    // fit; the others of the packing are kept.
    const char* names[] = {"compression", "shear at fixed volume", "shear at fixed pressure"};
    const std::string* why[] = {&c.diagnosis, &sv.diagnosis, &sp.diagnosis};
    const bool ok[] = {c.ok, sv.ok, sp.ok};
    for (int k = 0; k < 3; ++k)
        if (!ok[k])
            std::fprintf(stderr, "rearrangements: N = %d seed %d, %s: %s\n", n, seed, names[k],
                         why[k]->c_str());
    const bool found[] = {c.ok && c.changed, sv.ok && sv.changed, sp.ok && sp.changed};
    const double nan = std::nan("");
    std::printf("%s,%d,%d,%d,%d,%.6e,%.6e,%d,%ld,%ld,%.6e,%.6e,%ld,%ld,%.6e,%ld,%ld,%.3f\n",
                o.boundary.c_str(), D, n, voxels, seed, c.pressure, found[0] ? c.dp_b : nan,
                c.increment, long(c.changes.broken.size()), long(c.changes.made.size()),
                found[1] ? sv.gamma_b : nan, found[1] ? sv.pressure_b : nan,
                long(sv.changes.broken.size()), long(sv.changes.made.size()),
                found[2] ? sp.gamma_b : nan, long(sp.changes.broken.size()),
                long(sp.changes.made.size()), seconds_since(t0));
    std::fflush(stdout);
    // 4. Collected for the fits.
    fits[0].add(found[0], n, c.dp_b);
    fits[1].add(found[1], n, sv.gamma_b);
    fits[2].add(found[2], n, sp.gamma_b);
    return c.ok && sv.ok && sp.ok ? 0 : 1;
}

/// 1. One packing of n grains per voxel (seed) in the boundary asked for, jammed or tessellated.
template <int D>
int one(const options& o, int n, int seed, std::array<samples, 3>& fits) {
    jamming_params<double> jp;
    jp.protocol = jamming_protocol::fast;
    jp.minimiser.which = minimize::method::newton;
    jp.target_pressure = o.pt;
    auto jammed = [&](auto s, Eigen::VectorXd x) {
        const auto jr = jam(s, x, jp);
        if (!jr.converged) {
            std::fprintf(stderr, "rearrangements: N = %d seed %d did not jam: %s\n", n, seed,
                         jr.diagnosis.c_str());
            return 1;
        }
        return tests(s, x, o, 1, seed, jp.minimiser, fits);
    };
    const auto radius = bidisperse_radii<double>(n);
    if (o.boundary == "pbc") {
        const auto box = cube_for_fraction<D, double>(radius, 0.3);
        return jammed(periodic_scene<D, harmonic, double>(box, radius),
                      random_positions<D, double>(box, n, std::uint64_t(seed)));
    }
    if (o.boundary == "fix") {
        auto [s, x] = voxel_start<fixed_scene<D>>(radius, 0.3, mat<D, double>::Identity(),
                                                  std::uint64_t(seed));
        return jammed(std::move(s), std::move(x));
    }
    // tess, tess-held: 2^D voxels jammed alone (seeds 100 seed, 100 seed + 1, ...), each in its own
    // voxel of the 2 x 2 (x 2) tessellation, exterior held, interior free, relaxed together. To a
    // max force of 1e-13, not 1e-14: an interior vertex is held by the grain-wall contacts of every
    // facet around it, a stiffness k = 50-75 (3D, N_i = 32), and moving it by one spacing of
    // doubles at its position (8.9e-16) changes its force by k times that: its floor is
    // ~k 8.9e-16 / 2 = 2.4e-14 (docs/PHYSICS.md section 4.5).
    const int voxels = 1 << D;
    int failed = 0;
    std::string why;
    const auto library = jam_voxel_library<D>(n, voxels, 100 * std::uint64_t(seed), jp,
                                              mat<D, double>::Identity(), &failed, &why);
    if (failed > 0) {
        std::fprintf(stderr, "rearrangements: a voxel of N = %d seed %d did not jam: %s\n", n, seed,
                     why.c_str());
        return 1;
    }
    std::vector<int> assign(static_cast<std::size_t>(voxels));
    std::iota(assign.begin(), assign.end(), 0);
    auto [s, x] = tessellate<flexible_scene<D>>(library, assign, 2);
    minimize::choice<double> relax = jp.minimiser;
    if (o.boundary == "tess") {
        x = s.set_free(x, tessellation_free_mask(s.boundary().mesh(), 0, 0));
        relax.force_tol = 1e-13;
    }
    const auto r = minimize::run(s, x, relax);
    if (!r.converged()) {
        std::fprintf(stderr, "rearrangements: tessellation of seed %d did not relax: %s\n", seed,
                     r.diagnosis.c_str());
        return 1;
    }
    return tests(s, x, o, voxels, seed, relax, fits);
}

template <int D>
int run(const options& o) {
    std::printf("boundary,D,N,voxels,seed,pressure,dp_b,increment,compress_broken,"
                "compress_made,dgamma_b,pressure_at_dgamma_b,shear_broken,shear_made,"
                "dgamma_b_held_p,held_p_broken,held_p_made,seconds\n");
    std::array<samples, 3> fits;
    int failed = 0;
    for (const int n : o.n)
        for (int seed = 1; seed <= o.seeds; ++seed)
            failed += one<D>(o, n, seed, fits);
    const slope_fit fp = fit(fits[0].n, fits[0].value), fv = fit(fits[1].n, fits[1].value),
                    fh = fit(fits[2].n, fits[2].value);
    std::fprintf(stderr,
                 "rearrangements: %dD %s, p_t = %g, %zu/%zu/%zu packings with a change (%d "
                 "failed): dp_b ~ N^(%.2f +- %.2f), dgamma_b ~ N^(%.2f +- %.2f) at fixed volume, "
                 "N^(%.2f +- %.2f) at fixed pressure (the paper: -2 and -1)\n",
                 D, o.boundary.c_str(), o.pt, fits[0].n.size(), fits[1].n.size(), fits[2].n.size(),
                 failed, fp.slope, fp.error, fv.slope, fv.error, fh.slope, fh.error);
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
    if ((dim != 2 && dim != 3) ||
        (o.boundary != "pbc" && o.boundary != "fix" && o.boundary != "tess" &&
         o.boundary != "tess-held") ||
        !(o.pt > 0) || o.seeds < 1 || !sizes_ok) {
        std::fprintf(stderr, "usage: rearrangements DIM(2|3) [BOUNDARY=pbc|fix|tess|tess-held] "
                             "[PT=1e-7] [SEEDS=3] [N ...=16 32 64] (N even; tess: per voxel)\n");
        return 2;
    }
    return dim == 2 ? run<2>(o) : run<3>(o);
}
