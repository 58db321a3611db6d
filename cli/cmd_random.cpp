/// @file cmd_random.cpp  `granvox random-tensors`: M random cubic+triclinic tensors per delta
/// over log-spaced delta (paper Appendix E, Fig. 2a shaded regions), A_G, A_C and stability to
/// HDF5 (schema in docs/FORMAT.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "command.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/tensor/anisotropy.hpp"
#include "granvox/tensor/random.hpp"
#include "granvox/version.hpp"

namespace granvox::cli {

namespace {

struct sample {
    std::vector<double> delta;
    std::vector<double> A_G, A_C, min_eig; // row-major [delta][k]
    std::vector<std::uint8_t> stable;
    double t_generate = 0, t_analyse = 0;
};

template <int D>
sample draw(const std::vector<double>& deltas, long per_delta, std::uint64_t seed,
            convention conv) {
    using clock = std::chrono::steady_clock;
    sample s;
    s.delta = deltas;
    const std::size_t total = deltas.size() * std::size_t(per_delta);
    s.A_G.resize(total);
    s.A_C.resize(total);
    s.min_eig.resize(total);
    s.stable.resize(total);
    std::vector<voigt_matrix<D, double>> batch(static_cast<std::size_t>(per_delta));
    for (std::size_t i = 0; i < deltas.size(); ++i) {
        // One stream per delta, so that each row is reproducible on its own.
        std::mt19937_64 rng(seed + 0x9E3779B97F4A7C15ull * (i + 1));
        auto t0 = clock::now();
        for (std::size_t k = 0; k < batch.size(); ++k) {
            const auto r = random_elastic_tensor<D, double>(deltas[i], rng);
            batch[k] = r.C;
            s.min_eig[i * batch.size() + k] = r.min_eigenvalue;
            s.stable[i * batch.size() + k] = r.stable ? 1 : 0;
        }
        auto t1 = clock::now();
        for (std::size_t k = 0; k < batch.size(); ++k) {
            const auto a = anisotropy<D, double>(batch[k], conv);
            s.A_G[i * batch.size() + k] = a.A_G;
            s.A_C[i * batch.size() + k] = a.A_C;
        }
        auto t2 = clock::now();
        s.t_generate += std::chrono::duration<double>(t1 - t0).count();
        s.t_analyse += std::chrono::duration<double>(t2 - t1).count();
    }
    return s;
}

/// Median of the finite values x[k] with stable[k] set (stable tensors have G_DC > 0).
double stable_median(const std::vector<double>& all, const std::vector<std::uint8_t>& stable,
                     std::size_t begin, std::size_t end) {
    std::vector<double> x;
    for (std::size_t k = begin; k < end; ++k)
        if (stable[k] && std::isfinite(all[k]))
            x.push_back(all[k]);
    if (x.empty())
        return std::nan("");
    const auto mid = x.begin() + std::ptrdiff_t(x.size() / 2);
    std::nth_element(x.begin(), mid, x.end());
    return *mid;
}

} // namespace

int run_random_tensors(std::span<char*> args) {
    return guarded("random-tensors", [&] {
        po::options_description opts("options");
        int dim = 3, n_delta = 41;
        long per_delta = 10000;
        std::uint64_t seed = 1;
        double dmin = 1e-5, dmax = 1e5;
        std::string conv_name, out;
        opts.add_options()("help,h", "this text")("json", "machine-readable summary on stdout")(
            "dim", po::value(&dim)->default_value(3), "dimension, 2 or 3")(
            "per-delta", po::value(&per_delta)->default_value(10000), "tensors per delta (M)")(
            "deltas", po::value(&n_delta)->default_value(41), "number of log-spaced deltas")(
            "delta-min", po::value(&dmin)->default_value(1e-5),
            "smallest delta")("delta-max", po::value(&dmax)->default_value(1e5), "largest delta")(
            "seed", po::value(&seed)->default_value(1), "random seed")(
            "convention", po::value(&conv_name)->default_value("paper"),
            "shear-probe normalisation: engineering | paper")("out", po::value(&out)->required(),
                                                              "output HDF5 file");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm,
                           "granvox random-tensors [--dim D] [--per-delta M] [--deltas K] "
                           "[--seed S] --out FILE.h5 [--json]\n\n"
                           "C = C_cubic + delta C_triclinic, entries N(0,1), unit spectral norm;\n"
                           "delta -> 0 is cubic (2D: square), delta -> inf triclinic."))
            return exit_ok;
        if (dim != 2 && dim != 3)
            throw usage_error("--dim must be 2 or 3, got " + std::to_string(dim));
        if (per_delta < 1)
            throw usage_error("--per-delta must be at least 1");
        if (n_delta < 1)
            throw usage_error("--deltas must be at least 1");
        if (!(dmin > 0) || !(dmax >= dmin) || !std::isfinite(dmax))
            throw usage_error("need 0 < --delta-min <= --delta-max < inf");
        const convention conv = parse_convention(conv_name);
        std::vector<double> deltas(static_cast<std::size_t>(n_delta));
        for (int i = 0; i < n_delta; ++i)
            deltas[std::size_t(i)] =
                n_delta == 1 ? dmin
                             : std::exp(std::log(dmin) + (std::log(dmax) - std::log(dmin)) *
                                                             double(i) / double(n_delta - 1));
        const sample s = dim == 2 ? draw<2>(deltas, per_delta, seed, conv)
                                  : draw<3>(deltas, per_delta, seed, conv);

        write_h5_atomically(out, "random-tensors", [&](io::h5_file& f) {
            f.set_attribute("dimension", std::int64_t(dim));
            f.set_attribute("convention", std::string(to_string(conv)));
            f.set_attribute("seed", std::int64_t(seed));
            f.set_attribute("per_delta", std::int64_t(per_delta));
            f.set_attribute("definition", "C = C_cubic + delta C_triclinic, N(0,1) entries, "
                                          "unit spectral norm; stable = all eigenvalues > 0");
            const std::vector<std::size_t> shape{deltas.size(), std::size_t(per_delta)};
            const io::write_options z{4, {}};
            f.write_dataset("delta", s.delta);
            f.write_dataset("A_G", s.A_G.data(), shape, z);
            f.write_dataset("A_C", s.A_C.data(), shape, z);
            f.write_dataset("min_eigenvalue", s.min_eig.data(), shape, z);
            f.write_dataset("stable", s.stable.data(), shape, z);
        });

        nlohmann::json rows = nlohmann::json::array();
        for (std::size_t i = 0; i < deltas.size(); ++i) {
            const auto b = std::size_t(per_delta) * i, e = b + std::size_t(per_delta);
            long n_stable = 0;
            for (std::size_t k = b; k < e; ++k)
                n_stable += s.stable[k];
            rows.push_back(
                {{"delta", deltas[i]},
                 {"stable_fraction", double(n_stable) / double(per_delta)},
                 {"median_A_G_stable", io::json_number(stable_median(s.A_G, s.stable, b, e))},
                 {"median_A_C_stable", io::json_number(stable_median(s.A_C, s.stable, b, e))}});
        }
        const double total = double(deltas.size()) * double(per_delta);
        if (vm.count("json")) {
            print_json({{"command", "random-tensors"},
                        {"dimension", dim},
                        {"convention", to_string(conv)},
                        {"tensors", total},
                        {"seconds_generate", s.t_generate},
                        {"seconds_analyse", s.t_analyse},
                        {"out", out},
                        {"deltas", rows}});
        } else {
            std::printf(
                "%.0f tensors (D = %d) -> %s\ngenerate %.3f s, analyse %.3f s "
                "(%.1f ns per tensor)\nmedians over the stable tensors\n%12s %8s %12s %12s\n",
                total, dim, out.c_str(), s.t_generate, s.t_analyse, 1e9 * s.t_analyse / total,
                "delta", "stable", "median A_G", "median A_C");
            for (const auto& r : rows)
                std::printf("%12.4g %8.4f %12.4g %12.4g\n", r["delta"].get<double>(),
                            r["stable_fraction"].get<double>(),
                            r["median_A_G_stable"].is_null() ? std::nan("")
                                                             : r["median_A_G_stable"].get<double>(),
                            r["median_A_C_stable"].is_null()
                                ? std::nan("")
                                : r["median_A_C_stable"].get<double>());
        }
        return exit_ok;
    });
}

} // namespace granvox::cli
