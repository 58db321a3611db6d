/// @file machine.bench.cpp  What this machine can do, for the estimates of docs/BENCHMARKS.md
/// "Where a FIRE step goes": the clock (a chain of dependent integer adds, one a cycle), a
/// STREAM-like triad a = b + s c from L1-sized to memory-sized arrays, the throughput of double
/// multiply-adds (independent chains), of square roots and divisions (scalar, and over an array
/// through Eigen's packet math, as the build's instruction set allows), and of indexed loads
/// (x[idx[k]] over an L1-resident table, the access pattern of a pair loop); and the cost of a
/// first touch of a fresh 4 KiB page (a minor page fault; Linux), which sets what a cold process
/// pays for the memory it touches.
///
/// usage: bench_machine
/// Each figure is the best of 7 repeats.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/Dense>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace {

double sink = 0; // keeps results alive

template <class F>
double best_seconds(F&& f) {
    double best = 1e30;
    for (int r = 0; r < 7; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        best = std::min(
            best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
}

/// GHz from a chain of dependent adds (one cycle each on every x86-64 core of the last decade).
double clock_ghz() {
    const long n = 200000000;
    const double s = best_seconds([&] {
        long x = 1;
        for (long k = 0; k < n; ++k) {
#if defined(__x86_64__)
            asm volatile("add $1, %0" : "+r"(x));
#else
            x = x * 3 + 1;
#endif
        }
        sink += double(x);
    });
    return double(n) / s * 1e-9;
}

/// Triad a = b + s c over arrays of `bytes` in all (three arrays), repeated to ~2e8 elements.
double triad_gbs(std::size_t bytes) {
    const std::size_t n = std::max<std::size_t>(64, bytes / (3 * sizeof(double)));
    std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
    const long reps = std::max<long>(1, long(2e8 / double(n)));
    const double s = best_seconds([&] {
        for (long r = 0; r < reps; ++r) {
            const double q = 1.0 + 1e-9 * double(r);
            for (std::size_t k = 0; k < n; ++k)
                a[k] = b[k] + q * c[k];
            sink += a[std::size_t(r) % n];
        }
    });
    return 3.0 * double(n) * sizeof(double) * double(reps) / s * 1e-9;
}

/// Double flops a second: y = y * m + c over 8 and over 64 independent chains (2 flops each);
/// 64 chains (an Eigen array, in packets) hide the latency of the multiply and the add, so that
/// figure is the throughput the build's instructions allow.
template <int Chains>
double fma_gflops() {
    const long n = 400000000 / Chains;
    using chains = Eigen::Array<double, Chains, 1>;
    const double s = best_seconds([&] {
        chains y = chains::LinSpaced(Chains, 1.0, 2.0);
        const double m = 0.999999999, c = 1e-9;
        for (long k = 0; k < n; ++k)
            y = y * m + c;
        sink += y.sum();
    });
    return 2.0 * Chains * double(n) / s * 1e-9;
}

/// ns per element: y = sqrt(x) and y = a / x over an L1-resident array, scalar (std::sqrt, one
/// call each) and through Eigen's arrays (packet instructions of the build's instruction set).
void sqrt_div(double& ns_sqrt_scalar, double& ns_div_scalar, double& ns_sqrt_eigen,
              double& ns_div_eigen) {
    const Eigen::Index n = 1024;
    const long reps = 100000;
    Eigen::ArrayXd x = Eigen::ArrayXd::LinSpaced(n, 1.0, 2.0), y(n);
    ns_sqrt_scalar = best_seconds([&] {
                         for (long r = 0; r < reps; ++r) {
                             for (Eigen::Index k = 0; k < n; ++k)
                                 y[k] = std::sqrt(x[k]);
                             sink += y[r % n];
                         }
                     }) /
                     double(n * reps) * 1e9;
    ns_div_scalar = best_seconds([&] {
                        for (long r = 0; r < reps; ++r) {
                            const double a = 1.0 + 1e-9 * double(r);
                            for (Eigen::Index k = 0; k < n; ++k)
                                y[k] = a / x[k];
                            sink += y[r % n];
                        }
                    }) /
                    double(n * reps) * 1e9;
    ns_sqrt_eigen = best_seconds([&] {
                        for (long r = 0; r < reps; ++r) {
                            y = x.sqrt();
                            sink += y[r % n];
                        }
                    }) /
                    double(n * reps) * 1e9;
    ns_div_eigen = best_seconds([&] {
                       for (long r = 0; r < reps; ++r) {
                           y = (1.0 + 1e-9 * double(r)) / x;
                           sink += y[r % n];
                       }
                   }) /
                   double(n * reps) * 1e9;
}

/// ns per indexed load t[idx[k]] (sum of the loaded values), table of 3072 doubles (a 3D
/// N = 1024 configuration, L1-resident), random indices.
double gather_ns() {
    const int n = 3072, m = 1 << 16;
    std::vector<double> t(n);
    std::iota(t.begin(), t.end(), 0.0);
    std::vector<int> idx(m);
    std::mt19937 rng(1);
    for (int& i : idx)
        i = int(rng() % unsigned(n));
    const long reps = 2000;
    return best_seconds([&] {
               double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
               for (long r = 0; r < reps; ++r)
                   for (int k = 0; k < m; k += 4) {
                       s0 += t[std::size_t(idx[std::size_t(k)])];
                       s1 += t[std::size_t(idx[std::size_t(k) + 1])];
                       s2 += t[std::size_t(idx[std::size_t(k) + 2])];
                       s3 += t[std::size_t(idx[std::size_t(k) + 3])];
                   }
               sink += s0 + s1 + s2 + s3;
           }) /
           double(long(m) * reps) * 1e9;
}

/// us per first touch of a 4 KiB page of a fresh anonymous mapping (64 MiB), best of 3.
double page_fault_us() {
#if defined(__linux__)
    const std::size_t bytes = std::size_t(64) << 20, page = 4096;
    double best = 1e30;
    for (int r = 0; r < 3; ++r) {
        void* m = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m == MAP_FAILED)
            return -1;
        volatile char* p = static_cast<char*>(m);
        const auto t0 = std::chrono::steady_clock::now();
        for (std::size_t k = 0; k < bytes; k += page)
            p[k] = 1;
        best = std::min(
            best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        munmap(m, bytes);
    }
    return best / double(bytes / page) * 1e6;
#else
    return -1;
#endif
}

} // namespace

int main() {
    std::printf("clock %.2f GHz (dependent adds)\n", clock_ghz());
    for (std::size_t kb : {24, 384, 6144, 196608})
        std::printf("triad over %zu KiB: %.1f GB/s\n", kb, triad_gbs(kb * 1024));
    std::printf("multiply-add: %.1f Gflop/s (8 independent chains), %.1f Gflop/s (64)\n",
                fma_gflops<8>(), fma_gflops<64>());
    double a, b, c, d;
    sqrt_div(a, b, c, d);
    std::printf("sqrt %.3f ns, divide %.3f ns a double (scalar); through Eigen's packets %.3f ns, "
                "%.3f ns (packet size %d)\n",
                a, b, c, d, int(Eigen::internal::packet_traits<double>::size));
    std::printf("indexed load from an L1 table: %.3f ns\n", gather_ns());
    std::printf("first touch of a fresh 4 KiB page: %.2f us\n", page_fault_us());
    std::printf("(sink %g)\n", sink);
}
