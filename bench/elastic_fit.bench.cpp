/// @file elastic_fit.bench.cpp  Speed against error of the elastic fits
/// (tensor/elastic_inversion.hpp) on the crystal database: for every crystal (3D), its exact wave
/// moduli along K directions of the half sphere fitted from S starts, and its exact Young's and
/// shear moduli along the same directions fitted by the linear route.
///
/// usage: bench_elastic_fit [CRYSTALS=data/crystals_2015.json.gz] [STEP=1]
///
/// Every STEP-th crystal. Per (K, starts): ms per fit; how many fits give C back to 1e-6
/// (relative Frobenius error), how many miss it but say so (an rms residual above 1e-10, which
/// exact data do not leave, or other tensors that fit as well: `alternatives`), and how many miss
/// it silently. Exact data, so that a miss is the search's, not the noise's.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "granvox/io/crystal_db.hpp"
#include "granvox/tensor/elastic_inversion.hpp"

namespace {

using namespace granvox;
using clock_type = std::chrono::steady_clock;

} // namespace

int main(int argc, char** argv) try {
    const std::string db = argc > 1 ? argv[1] : "data/crystals_2015.json.gz";
    const int step = argc > 2 ? std::atoi(argv[2]) : 1;
    if (step < 1) {
        std::fprintf(stderr, "bench_elastic_fit: STEP must be a positive integer\n");
        return 2;
    }
    std::vector<voigt_matrix<3, double>> tensors;
    const auto crystals = io::read_crystal_db(db);
    for (std::size_t k = 0; k < crystals.size(); k += std::size_t(step))
        tensors.push_back((crystals[k].elastic_tensor + crystals[k].elastic_tensor.transpose()) /
                          2);
    std::printf("%zu crystals\n", tensors.size());
    for (const int K : {8, 10, 15, 30}) {
        const auto n = measurement_directions<3>(K);
        std::vector<wave_measurements<3>> waves;
        std::vector<modulus_measurements<3>> moduli;
        for (const auto& C : tensors) {
            waves.push_back(wave_measurements_of<3>(C, n));
            moduli.push_back(modulus_measurements_of<3>(C, n));
        }
        for (const int starts : {2, 8, 24}) {
            inversion_options o;
            o.starts = starts;
            int right = 0, said = 0, silent = 0;
            const auto t0 = clock_type::now();
            std::vector<elastic_fit<3>> fits;
            for (const auto& w : waves)
                fits.push_back(fit_wave_moduli<3>(w, o));
            const double ms =
                std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
            for (std::size_t k = 0; k < fits.size(); ++k) {
                const auto& f = fits[k];
                if (relative_difference(f.C, tensors[k]) <= 1e-6)
                    ++right;
                else if (f.rms_residual > 1e-10 || f.alternatives > 0 || !f.determined)
                    ++said;
                else
                    ++silent;
            }
            std::printf("waves K=%2d starts %2d: %.3f ms a fit; C to 1e-6 %d, missed and said %d, "
                        "missed silently %d\n",
                        K, starts, ms / double(fits.size()), right, said, silent);
        }
        int right = 0;
        const auto t0 = clock_type::now();
        std::vector<elastic_fit<3>> fits;
        for (const auto& m : moduli)
            fits.push_back(fit_engineering_moduli<3>(m));
        const double ms = std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
        for (std::size_t k = 0; k < fits.size(); ++k)
            right += relative_difference(fits[k].C, tensors[k]) <= 1e-6;
        std::printf("E,G   K=%2d: %.4f ms a fit; C to 1e-6 %d\n", K, ms / double(fits.size()),
                    right);
    }
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_elastic_fit: %s\n", e.what());
    return 2;
}
