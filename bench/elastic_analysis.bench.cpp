/// @file elastic_analysis.bench.cpp  Speed against error of the elastic analysis
/// (tensor/elastic_analysis.hpp): the cost of each part per tensor, and how often its searches
/// miss the optimum an exhaustive search finds, for D = 2 and 3 and for the crystal database.
///
/// usage: bench_elastic_analysis [TENSORS=60] [CRYSTALS=data/crystals_2015.json.gz]
///
/// Per dimension, over TENSORS random tensors C_cubic + delta C_triclinic (delta 0.05, 0.5, 5 in
/// turn; tensor/random.hpp) made positive definite:
/// - ms per tensor of the directional extremes, the wave extremes, the closest symmetric tensors
///   and the whole analysis;
/// - directional: the largest shortfall of the E and G extremes against a dense sample (3D 20000
///   directions and, for G, 48 in-plane angles each; 2D 20000), > 0 where the sample beat the
///   search;
/// - symmetry: per class, how often the distance exceeds that of an exhaustive search (10000
///   rotations, Newton searches from the best 80) by more than 1e-9, and the worst relative
///   excess.
/// Then the whole analysis of every crystal of the database (3D): seconds in all.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "granvox/io/crystal_db.hpp"
#include "granvox/tensor/elastic_analysis.hpp"
#include "granvox/tensor/random.hpp"

namespace {

using namespace granvox;
using clock_type = std::chrono::steady_clock;

double ms_since(clock_type::time_point t0) {
    return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

template <int D>
std::vector<voigt_matrix<D, double>> tensors_of(int count) {
    std::mt19937_64 rng(7);
    std::vector<voigt_matrix<D, double>> out;
    const double deltas[] = {0.05, 0.5, 5.0};
    for (int k = 0; k < count; ++k) {
        voigt_matrix<D, double> C = random_elastic_tensor<D, double>(deltas[k % 3], rng).C;
        const double lo =
            Eigen::SelfAdjointEigenSolver<voigt_matrix<D, double>>(C).eigenvalues()[0];
        if (lo < 0.05)
            C += (0.05 - lo) * voigt_matrix<D, double>::Identity();
        out.push_back(C);
    }
    return out;
}

template <int D>
void run(int count) {
    const auto tensors = tensors_of<D>(count);
    analyse_elasticity<D>(tensors.front()); // build the static tables once
    double t_dir = 0, t_wave = 0, t_sym = 0, t_all = 0;
    double short_E = -1e300, short_G = -1e300; // the largest shortfall: < 0 where never beaten
    const auto& classes = symmetry_classes<D>();
    std::vector<int> misses(classes.size(), 0);
    std::vector<double> worst(classes.size(), 0);
    const auto dense = direction_samples<D>(20000);
    const auto exhaustive = rotation_samples<D>(D == 3 ? 10000 : 3600, 99);
    for (const auto& C : tensors) {
        auto t0 = clock_type::now();
        const directional_extremes<D> x = directional_extremes_of<D>(C);
        t_dir += ms_since(t0);
        t0 = clock_type::now();
        (void)wave_extremes_of<D>(C, 1.0);
        t_wave += ms_since(t0);
        t0 = clock_type::now();
        const auto closest = closest_symmetric_tensors<D>(C);
        t_sym += ms_since(t0);
        t0 = clock_type::now();
        (void)analyse_elasticity<D>(C);
        t_all += ms_since(t0);

        voigt_matrix<D, double> S;
        compliance<D, double>(C, S);
        double e_lo = 1e300, e_hi = -1e300, g_lo = 1e300, g_hi = -1e300;
        const int spins = D == 3 ? 48 : 1;
        for (const auto& n : dense) {
            const double e = young_modulus<D>(S, n);
            e_lo = std::min(e_lo, e);
            e_hi = std::max(e_hi, e);
            const vec<D, double> u = perpendicular<D>(n);
            for (int s = 0; s < spins; ++s) {
                vec<D, double> m = u;
                if constexpr (D == 3) {
                    const double a = 3.141592653589793 * s / spins;
                    m = std::cos(a) * u + std::sin(a) * n.cross(u);
                }
                const double g = shear_modulus<D>(S, n, m);
                g_lo = std::min(g_lo, g);
                g_hi = std::max(g_hi, g);
            }
        }
        short_E = std::max({short_E, (x.E.min.value - e_lo) / e_lo, (e_hi - x.E.max.value) / e_hi});
        short_G = std::max({short_G, (x.G.min.value - g_lo) / g_lo, (g_hi - x.G.max.value) / g_hi});

        const voigt_matrix<D, double> K = to_kelvin<D, double>(C);
        for (std::size_t k = 1; k + 1 < classes.size(); ++k) {
            const auto& res = projector<D>(k).residual;
            const detail::class_objective<D> f{K, res};
            std::vector<std::pair<double, std::size_t>> order;
            for (std::size_t s = 0; s < exhaustive.size(); ++s)
                order.push_back({f(exhaustive[s]), s});
            std::partial_sort(order.begin(), order.begin() + 80, order.end());
            double best = 1e300;
            for (int r = 0; r < 80; ++r)
                best = std::min(
                    best, minimise_rotation<D>(f, exhaustive[order[std::size_t(r)].second]).value);
            const double d = std::sqrt(best) / K.norm();
            if (closest[k].distance > d + 1e-9) {
                ++misses[k];
                worst[k] = std::max(worst[k], closest[k].distance / d - 1);
            }
        }
    }
    std::printf("%dD %d tensors: ms per tensor: directional %.3f, waves %.3f, symmetry %.3f, "
                "whole analysis %.3f\n",
                D, count, t_dir / count, t_wave / count, t_sym / count, t_all / count);
    std::printf("%dD directional extremes short of a dense sample by at most: E %.2e, G %.2e "
                "(< 0: the search is better)\n",
                D, short_E, short_G);
    for (std::size_t k = 1; k + 1 < classes.size(); ++k)
        std::printf("%dD symmetry %-12s misses %d/%d, worst relative excess %.3g\n", D,
                    std::string(to_string(classes[k].id)).c_str(), misses[k], count, worst[k]);
}

} // namespace

int main(int argc, char** argv) try {
    const int count = argc > 1 ? std::atoi(argv[1]) : 60;
    const std::string db = argc > 2 ? argv[2] : "data/crystals_2015.json.gz";
    if (count < 1) {
        std::fprintf(stderr, "bench_elastic_analysis: TENSORS must be a positive integer\n");
        return 2;
    }
    run<2>(count);
    run<3>(count);
    const auto crystals = io::read_crystal_db(db);
    const auto t0 = clock_type::now();
    long singular = 0;
    for (const auto& c : crystals) {
        try {
            (void)analyse_elasticity<3>(c.elastic_tensor);
        } catch (const std::invalid_argument&) {
            ++singular;
        }
    }
    std::printf("crystals: %zu analysed in %.3f s (%.3f ms each), %ld singular\n", crystals.size(),
                ms_since(t0) / 1e3, ms_since(t0) / double(crystals.size()), singular);
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_elastic_analysis: %s\n", e.what());
    return 2;
}
