/// @file factorisation.bench.cpp  The sparse factorisation behind linear response, by ordering
/// and library, on one packing: Eigen SimplicialLDLT with AMD (what granvox uses), and where the
/// optional packages are installed Eigen's METIS ordering (libmetis-dev) and CHOLMOD's supernodal
/// LL^T (libsuitesparse-dev; its speed depends on the BLAS behind it). Neither optional package is
/// a granvox dependency; this bench measures whether one should be (docs/BENCHMARKS.md).
///
/// usage: bench_factorisation PACKING.h5 [REPS=3]   (a 3D packing written by `granvox jam`)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <Eigen/SparseCholesky>
#if defined(GRANVOX_HAVE_METIS)
#include <Eigen/MetisSupport>
#endif
#if defined(GRANVOX_HAVE_CHOLMOD)
#include <Eigen/CholmodSupport>
#endif

#include "granvox/core/allocator.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/scene/scene.hpp"

namespace {

using clk = std::chrono::steady_clock;
double ms(clk::time_point a, clk::time_point b) {
    return 1e3 * std::chrono::duration<double>(b - a).count();
}

} // namespace

int main(int argc, char** argv) {
    using namespace granvox;
    keep_freed_memory();
    if (argc < 2) {
        std::fprintf(stderr, "usage: bench_factorisation PACKING.h5 [REPS=3]\n");
        return 2;
    }
    const int reps = argc > 2 ? std::atoi(argv[2]) : 3;
    try {
        io::h5_file f(argv[1], io::file_mode::read_only);
        const auto rec = io::read_packing<3, double>(f, "packing");
        periodic_scene<3, harmonic, double> s(periodic<3, double>(rec.cell), rec.radius);
        const Eigen::VectorXd x =
            Eigen::Map<const Eigen::VectorXd>(rec.positions.data(), rec.positions.size());
        // H + 1e-8 I: positive definite without the rattler and translation bookkeeping of
        // linear_response (the same pattern and, to 1e-8, the same values).
        const Eigen::SparseMatrix<double> H = s.hessian(x);
        Eigen::SparseMatrix<double> I(H.rows(), H.cols());
        I.setIdentity();
        const Eigen::SparseMatrix<double> A = H + 1e-8 * I;
        const Eigen::SparseMatrix<double> L = A.triangularView<Eigen::Lower>();
        std::printf("N %ld, %ld coordinates, nnz(H) %ld\n", long(s.size()), long(H.rows()),
                    long(H.nonZeros()));
        for (int r = 0; r < reps; ++r) {
            auto t0 = clk::now();
            Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower,
                                  Eigen::AMDOrdering<int>>
                amd(L);
            auto t1 = clk::now();
            std::printf("SimplicialLDLT + AMD   %8.2f ms  nnz(L) %ld\n", ms(t0, t1),
                        long(amd.matrixL().nestedExpression().nonZeros()));
#if defined(GRANVOX_HAVE_METIS)
            t0 = clk::now();
            Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower,
                                  Eigen::MetisOrdering<int>>
                metis(A);
            t1 = clk::now();
            std::printf("SimplicialLDLT + METIS %8.2f ms  nnz(L) %ld\n", ms(t0, t1),
                        long(metis.matrixL().nestedExpression().nonZeros()));
#endif
#if defined(GRANVOX_HAVE_CHOLMOD)
            t0 = clk::now();
            Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> chol(L);
            t1 = clk::now();
            std::printf("CHOLMOD supernodal LLT %8.2f ms  (info %d)\n", ms(t0, t1),
                        int(chol.info()));
#endif
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_factorisation: %s\n", e.what());
        return 2;
    }
}
