/// @file forces.bench.cpp  Cost of one energy + gradient evaluation of the periodic pair term
/// (the hot loop of every minimisation), of a list build and of the rebuild test that runs
/// before every evaluation; and of one grain-facet element Hessian of the walls, in closed form
/// (grain_facet_hessian, what the scenes use) against forward-mode AutoDiff of its gradient; and
/// the vector work of a FIRE 2.0 step outside the force evaluation.
///
/// usage: bench_forces [N=1024] [phi3=0.655] [phi2=0.86]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "granvox/energy/wall_term.hpp"
#include "granvox/minimize/fire.hpp"
#include "granvox/packing/jamming.hpp"

namespace {

template <int D>
void run(int n, double phi) {
    using namespace granvox;
    const auto radius = bidisperse_radii<double>(n);
    const auto box = cube_for_fraction<D, double>(radius, phi);
    Eigen::VectorXd x = random_positions<D, double>(box, n, 1), g(D * n);
    periodic_scene<D, harmonic, double> s(box, radius);
    s.energy_gradient(x, g); // build the list
    // Seconds a call of f, over `calls` calls.
    auto per_call = [](auto&& f, int calls = 2000) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < calls; ++k)
            f();
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / calls;
    };
    double sink = 0;
    const double t_eval = per_call([&] { sink += s.energy_gradient(x, g); });
    verlet_list<D, double> list(0.3);
    Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>> xm(x.data(), D, n);
    const double t_build = per_call([&] { list.build(xm, s.boundary(), s.radius()); }, 200);
    long stale = 0;
    const double t_check =
        per_call([&] { stale += list.needs_rebuild(xm, s.boundary(), s.radius()); });
    // The rest of a FIRE 2.0 step (minimize/fire.hpp): P = -g.v, the fused kick-mix-drift pass,
    // and the gradient summary (|g| and max |g_i|) of the trial point.
    Eigen::VectorXd v = Eigen::VectorXd::Constant(D * n, 1e-3), xt(D * n);
    const double t_dot = per_call([&] { sink += g.dot(v); });
    const double t_kick = per_call([&] {
        sink += minimize::detail::kick_mix_drift(v, x, g, xt, 1e-3, 0.1, 0.5, 1.0, 2.0, false);
    });
    const double t_summary = per_call([&] { sink += minimize::detail::summarize(g).max_abs; });
    std::printf(
        "D=%d N=%d phi=%.3f: energy+gradient %.2f us, list build %.1f us, needs_rebuild %.2f us "
        "(%zu listed pairs, %zu with an image, %zu contacts, cells %d); FIRE's vector work: "
        "power %.2f us, kick-mix-drift %.2f us, gradient summary %.2f us (sink %g)\n",
        D, n, phi, 1e6 * t_eval, 1e6 * t_build, 1e6 * t_check, list.size(),
        list.size() - list.direct(), s.contacts(x).size(), int(list.used_cells()), 1e6 * t_dot,
        1e6 * t_kick, 1e6 * t_summary, sink + double(stale));
}

/// One grain overlapping a tilted facet: the element Hessian both ways, reps times each.
template <int D>
void element(int reps) {
    using namespace granvox;
    constexpr int Q = D * (D + 1);
    Eigen::Matrix<double, Q, 1> q = Eigen::Matrix<double, Q, 1>::Zero(), g;
    q.template head<D>().setConstant(0.3);
    q[D - 1] = 0.2; // the grain 0.2 above the facet's plane, radius 0.5
    for (int k = 1; k < D; ++k)
        q[D + D * k + k - 1] = 1;
    q[D + D - 1] = 0.05; // tilted
    double sink = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < reps; ++k) {
        q[0] += 1e-12;
        sink += local::jacobian<Q, double>(
            q,
            [](const auto& qa, auto& ga) {
                typename std::decay_t<decltype(qa)>::Scalar ua;
                grain_facet_gradient<D>(harmonic{}, qa, 0.5, 1.0, ua, ga);
            },
            &g)(1, D);
    }
    const double t_ad =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < reps; ++k) {
        q[0] += 1e-12;
        sink += grain_facet_hessian<D, double>(harmonic{}, q, 0.5, 1.0, &g)(1, D);
    }
    const double t_closed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
    std::printf("D=%d grain-facet element Hessian: AutoDiff %.3f us, closed form %.3f us "
                "(sink %g)\n",
                D, 1e6 * t_ad, 1e6 * t_closed, sink);
}

} // namespace

int main(int argc, char** argv) {
    const int n = argc > 1 ? std::atoi(argv[1]) : 1024;
    const double phi3 = argc > 2 ? std::atof(argv[2]) : 0.655;
    const double phi2 = argc > 3 ? std::atof(argv[3]) : 0.86;
    if (n < 2 || n % 2) {
        std::fprintf(stderr, "usage: bench_forces [even N >= 2] [phi3] [phi2]\n");
        return 2;
    }
    run<3>(n, phi3);
    run<2>(n, phi2);
    element<3>(200000);
    element<2>(200000);
}
