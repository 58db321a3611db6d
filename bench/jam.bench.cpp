/// @file jam.bench.cpp  Cost of a FIRE 2.0 iteration inside jam(), end to end: a 3D N = 256 and
/// a 2D N = 1024 periodic packing jammed to p = 1e-4 with the fast protocol from seed 1. Prints the
/// time, steps, iterations, time per iteration, and the final pressure and first coordinate (the
/// same to the last bit for the same code path, so two builds can be compared on equal work).
///
/// usage: bench_jam
///        bench_jam D N P_T SEEDS PROTOCOL [ENTHALPY_MIN_PRESSURE=1e-4 [SKIN=0.3]]
///        bench_jam trace D N P_T SEED
/// The second form jams SEEDS packings (seeds 1 ...) with the named protocol; for enthalpy the
/// pressure below which the fast protocol finishes can be set (0: the enthalpy minimisation all
/// the way to P_T, docs/BENCHMARKS.md "Enthalpy route") and the Verlet skin (the list is exact
/// for every skin: only the cost of a step and the order of the pair sums change). The third jams
/// one packing with the fast protocol and says where its FIRE steps go: the steps and seconds of
/// the minimisations by range of phi, and for each of the costliest ten the steps FIRE 2.0 needs
/// from the same start to max force 1e-6, 1e-8, 1e-10, 1e-12 and 1e-14, with U and p there
/// (docs/BENCHMARKS.md "Where the initial jamming's steps go"). docs/BENCHMARKS.md compiles this
/// same file against an older commit's headers to compare.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "granvox/packing/jamming.hpp"

namespace {

template <int D>
void run(int n, double p, int seed,
         granvox::jamming_protocol proto = granvox::jamming_protocol::fast,
         double enthalpy_min_pressure = 1e-4, double skin = 0.3) {
    using namespace granvox;
    jamming_params<double> prm;
    prm.protocol = proto;
    prm.target_pressure = p;
    prm.enthalpy_min_pressure = enthalpy_min_pressure;
    const auto r = bidisperse_radii<double>(n);
    const auto box = cube_for_fraction<D, double>(r, prm.fast_phi_start_3d);
    periodic_scene<D> s(box, r, {}, skin);
    Eigen::VectorXd x = random_positions<D, double>(box, n, std::uint64_t(seed));
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = jam(s, x, prm);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("D=%d N=%d seed=%d: %.3f s, %ld steps, %ld iterations, %.3f us/iteration, "
                "p=%.17g x0=%.17g max_force=%.3g force_floor=%.3g%s%s\n",
                D, n, seed, t, res.steps, res.minimizer_iterations,
                1e6 * t / double(res.minimizer_iterations), double(res.pressure), x[0],
                double(res.max_force), double(res.force_floor),
                res.converged ? "" : " not converged: ", res.diagnosis.c_str());
}

/// The trace form: every minimisation of a fast-protocol jamming, then the costliest replayed.
template <int D>
void trace(int n, double p, int seed) {
    using namespace granvox;
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = p;
    const auto r = bidisperse_radii<double>(n);
    const auto box = cube_for_fraction<D, double>(r, prm.fast_phi_start_3d);
    periodic_scene<D> s(box, r);
    Eigen::VectorXd x = random_positions<D, double>(box, n, std::uint64_t(seed));
    struct step {
        long k, iterations;
        double phi, p;
        periodic_scene<D> scene;
        Eigen::VectorXd start;
    };
    // The costliest ten, with copies of their starts to replay; every step by range of phi.
    std::vector<step> costliest;
    const double bands[] = {0.0, D == 2 ? 0.78 : 0.60, D == 2 ? 0.83 : 0.64, 1.0};
    long band_count[3] = {}, band_steps[3] = {};
    double band_seconds[3] = {};
    const minimize::fire2_params<double> fp; // jam()'s default minimiser
    long k = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = jam(s, x, prm, [&](periodic_scene<D>& sc, Eigen::VectorXd& y) {
        step e{++k, 0, sc.packing_fraction(y), 0, sc, y};
        const auto t1 = std::chrono::steady_clock::now();
        const auto m = minimize::fire2(sc, y, fp);
        const double dt =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        e.iterations = m.iterations;
        e.p = sc.pressure(y);
        for (int b = 0; b < 3; ++b)
            if (e.phi >= bands[b] && e.phi < bands[b + 1]) {
                ++band_count[b];
                band_steps[b] += e.iterations;
                band_seconds[b] += dt;
            }
        costliest.push_back(std::move(e));
        if (costliest.size() > 10)
            costliest.erase(std::min_element(
                costliest.begin(), costliest.end(),
                [](const step& a, const step& b) { return a.iterations < b.iterations; }));
        return m;
    });
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("D=%d N=%d seed=%d p_t=%g: %.3f s, %ld minimisations, %ld FIRE steps%s\n", D, n,
                seed, p, t, res.steps, res.minimizer_iterations, res.converged ? "" : " (failed)");
    for (int b = 0; b < 3; ++b)
        std::printf("  phi in [%.2f, %.2f): %ld minimisations, %ld FIRE steps, %.3f s\n", bands[b],
                    bands[b + 1], band_count[b], band_steps[b], band_seconds[b]);
    std::printf("  costliest, in order (FIRE steps to max force 1e-6 / 1e-8 / 1e-10 / 1e-12 / "
                "1e-14 from the same start; U and p there):\n");
    for (const step& e : costliest) {
        std::printf("  #%ld phi %.6f, p %.3e:", e.k, e.phi, e.p);
        for (const double tol : {1e-6, 1e-8, 1e-10, 1e-12, 1e-14}) {
            auto sc = e.scene;
            Eigen::VectorXd y = e.start;
            minimize::fire2_params<double> q;
            q.force_tol = tol;
            const auto m = minimize::fire2(sc, y, q);
            std::printf(" %ld (U %.2e, p %.3e)", m.iterations, m.energy, sc.pressure(y));
        }
        std::printf("\n");
    }
}

} // namespace

int main(int argc, char** argv) try {
    if (argc == 6 && std::string(argv[1]) == "trace") {
        const int d = std::atoi(argv[2]), n = std::atoi(argv[3]), seed = std::atoi(argv[5]);
        const double p = std::atof(argv[4]);
        if ((d != 2 && d != 3) || n < 2 || n % 2 || !(p > 0) || seed < 1) {
            std::fprintf(stderr, "bench_jam trace: D 2 or 3, N even, P_T > 0, SEED >= 1\n");
            return 2;
        }
        d == 2 ? trace<2>(n, p, seed) : trace<3>(n, p, seed);
        return 0;
    }
    if (argc == 1) {
        run<3>(256, 1e-4, 1);
        run<2>(1024, 1e-4, 1);
        return 0;
    }
    if (argc < 6 || argc > 8) {
        std::fprintf(stderr, "usage: bench_jam [D N P_T SEEDS PROTOCOL [ENTHALPY_MIN_PRESSURE "
                             "[SKIN]]] | "
                             "trace D N P_T SEED\n");
        return 2;
    }
    const int d = std::atoi(argv[1]), n = std::atoi(argv[2]), seeds = std::atoi(argv[4]);
    const double p = std::atof(argv[3]), pe = argc >= 7 ? std::atof(argv[6]) : 1e-4;
    const double skin = argc == 8 ? std::atof(argv[7]) : 0.3;
    const auto proto = granvox::parse_jamming_protocol(argv[5]);
    if ((d != 2 && d != 3) || n < 2 || n % 2 || !(p > 0) || seeds < 1 || !(pe >= 0) ||
        !(skin > 0)) {
        std::fprintf(stderr, "bench_jam: D 2 or 3, N even, P_T > 0, SEEDS >= 1, "
                             "ENTHALPY_MIN_PRESSURE >= 0, SKIN > 0\n");
        return 2;
    }
    for (int seed = 1; seed <= seeds; ++seed)
        d == 2 ? run<2>(n, p, seed, proto, pe, skin) : run<3>(n, p, seed, proto, pe, skin);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_jam: %s\n", e.what());
    return 2;
}
