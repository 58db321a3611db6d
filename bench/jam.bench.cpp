/// @file jam.bench.cpp  Cost of a FIRE 2.0 iteration inside jam(), end to end: a 3D N = 256 and
/// a 2D N = 1024 periodic packing jammed to p = 1e-4 with the fast protocol from seed 1. Prints the
/// time, steps, iterations, time per iteration, and the final pressure and first coordinate (the
/// same to the last bit for the same code path, so two builds can be compared on equal work).
///
/// usage: bench_jam
/// docs/BENCHMARKS.md compiles this same file against an older commit's headers to compare.
#include <chrono>
#include <cstdio>

#include "granvox/packing/jamming.hpp"

namespace {

template <int D>
void run(int n, double p, int seed) {
    using namespace granvox;
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = p;
    const auto r = bidisperse_radii<double>(n);
    const auto box = cube_for_fraction<D, double>(r, prm.fast_phi_start_3d);
    periodic_scene<D> s(box, r);
    Eigen::VectorXd x = random_positions<D, double>(box, n, std::uint64_t(seed));
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = jam(s, x, prm);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("D=%d N=%d seed=%d: %.3f s, %ld steps, %ld iterations, %.3f us/iteration, "
                "p=%.17g x0=%.17g\n",
                D, n, seed, t, res.steps, res.minimizer_iterations,
                1e6 * t / double(res.minimizer_iterations), double(res.pressure), x[0]);
}

} // namespace

int main() {
    run<3>(256, 1e-4, 1);
    run<2>(1024, 1e-4, 1);
    return 0;
}
