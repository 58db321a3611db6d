/// @file jam.bench.cpp  Cost of a FIRE 2.0 iteration inside jam(), end to end: a 3D N = 256 and
/// a 2D N = 1024 periodic packing jammed to p = 1e-4 with the fast protocol from seed 1. Prints the
/// time, steps, iterations, time per iteration, and the final pressure and first coordinate (the
/// same to the last bit for the same code path, so two builds can be compared on equal work).
///
/// usage: bench_jam
///        bench_jam D N P_T SEEDS PROTOCOL [ENTHALPY_MIN_PRESSURE=1e-4]
/// The second form jams SEEDS packings (seeds 1 ...) with the named protocol; for enthalpy the
/// pressure below which the fast protocol finishes can be set (0: the enthalpy minimisation all
/// the way to P_T, docs/BENCHMARKS.md "Enthalpy route").
/// docs/BENCHMARKS.md compiles this same file against an older commit's headers to compare.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "granvox/packing/jamming.hpp"

namespace {

template <int D>
void run(int n, double p, int seed,
         granvox::jamming_protocol proto = granvox::jamming_protocol::fast,
         double enthalpy_min_pressure = 1e-4) {
    using namespace granvox;
    jamming_params<double> prm;
    prm.protocol = proto;
    prm.target_pressure = p;
    prm.enthalpy_min_pressure = enthalpy_min_pressure;
    const auto r = bidisperse_radii<double>(n);
    const auto box = cube_for_fraction<D, double>(r, prm.fast_phi_start_3d);
    periodic_scene<D> s(box, r);
    Eigen::VectorXd x = random_positions<D, double>(box, n, std::uint64_t(seed));
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = jam(s, x, prm);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("D=%d N=%d seed=%d: %.3f s, %ld steps, %ld iterations, %.3f us/iteration, "
                "p=%.17g x0=%.17g%s%s\n",
                D, n, seed, t, res.steps, res.minimizer_iterations,
                1e6 * t / double(res.minimizer_iterations), double(res.pressure), x[0],
                res.converged ? "" : " not converged: ", res.diagnosis.c_str());
}

} // namespace

int main(int argc, char** argv) try {
    if (argc == 1) {
        run<3>(256, 1e-4, 1);
        run<2>(1024, 1e-4, 1);
        return 0;
    }
    if (argc != 6 && argc != 7) {
        std::fprintf(stderr, "usage: bench_jam [D N P_T SEEDS PROTOCOL [ENTHALPY_MIN_PRESSURE]]\n");
        return 2;
    }
    const int d = std::atoi(argv[1]), n = std::atoi(argv[2]), seeds = std::atoi(argv[4]);
    const double p = std::atof(argv[3]), pe = argc == 7 ? std::atof(argv[6]) : 1e-4;
    const auto proto = granvox::parse_jamming_protocol(argv[5]);
    if ((d != 2 && d != 3) || n < 2 || n % 2 || !(p > 0) || seeds < 1 || !(pe >= 0)) {
        std::fprintf(stderr, "bench_jam: D 2 or 3, N even, P_T > 0, SEEDS >= 1, "
                             "ENTHALPY_MIN_PRESSURE >= 0\n");
        return 2;
    }
    for (int seed = 1; seed <= seeds; ++seed)
        d == 2 ? run<2>(n, p, seed, proto, pe) : run<3>(n, p, seed, proto, pe);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_jam: %s\n", e.what());
    return 2;
}
