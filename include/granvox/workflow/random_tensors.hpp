/// @file random_tensors.hpp  The random-tensor ensemble of `granvox random-tensors` (paper
/// Appendix E, Fig. 2a shaded regions), shared with the Python module: its options and their
/// checks, the sample (A_G, A_C, smallest eigenvalue and stability per tensor) and its HDF5 file
/// (schema in docs/FORMAT.md).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "granvox/core/parameter_error.hpp"
#include "granvox/io/atomic_write.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/tensor/anisotropy.hpp"
#include "granvox/tensor/random.hpp"

namespace granvox::workflow {

/// The options of the ensemble, as given.
struct random_options {
    int dim = 3, n_delta = 41;
    long per_delta = 10000;
    std::uint64_t seed = 1;
    double dmin = 1e-5, dmax = 1e5;
    std::string conv_name = "paper";
    convention conv = convention::paper; ///< set by check_random_options
    std::string out;                     ///< the HDF5 file to write ("": none)
    bool force = false;                  ///< overwrite an existing `out`
};

/// Checks o and parses its convention; parameter_error names the parameter; the output path is
/// checked before anything is drawn (io::check_new_output: refused if it exists, unless force).
inline void check_random_options(random_options& o) {
    if (o.dim != 2 && o.dim != 3)
        throw parameter_error("{dim} must be 2 or 3, got " + std::to_string(o.dim));
    if (o.per_delta < 1)
        throw parameter_error("{per_delta} must be at least 1");
    if (o.n_delta < 1)
        throw parameter_error("{deltas} must be at least 1");
    if (!(o.dmin > 0) || !(o.dmax >= o.dmin) || !std::isfinite(o.dmax))
        throw parameter_error("need 0 < {delta_min} <= {delta_max} < inf");
    o.conv = convention_names.parse_option("convention", o.conv_name);
    if (!o.out.empty())
        io::check_new_output(o.out, o.force);
}

/// The deltas of o: n_delta log-spaced values from dmin to dmax.
inline std::vector<double> random_deltas(const random_options& o) {
    std::vector<double> deltas(static_cast<std::size_t>(o.n_delta));
    for (int i = 0; i < o.n_delta; ++i)
        deltas[std::size_t(i)] =
            o.n_delta == 1 ? o.dmin
                           : std::exp(std::log(o.dmin) + (std::log(o.dmax) - std::log(o.dmin)) *
                                                             double(i) / double(o.n_delta - 1));
    return deltas;
}

/// The ensemble: per_delta tensors for each delta, row-major [delta][k].
struct random_sample {
    std::vector<double> delta;
    std::vector<double> A_G, A_C, min_eig; // row-major [delta][k]
    std::vector<std::uint8_t> stable;
    double t_generate = 0, t_analyse = 0;
};

/// Draws the ensemble of dimension D (each delta its own stream, reproducible on its own).
template <int D>
random_sample draw(const std::vector<double>& deltas, long per_delta, std::uint64_t seed,
                   convention conv) {
    using clock = std::chrono::steady_clock;
    random_sample s;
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
inline double stable_median(const std::vector<double>& all, const std::vector<std::uint8_t>& stable,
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

/// The ensemble of o (checked).
inline random_sample draw_random_tensors(const random_options& o) {
    const std::vector<double> deltas = random_deltas(o);
    return o.dim == 2 ? draw<2>(deltas, o.per_delta, o.seed, o.conv)
                      : draw<3>(deltas, o.per_delta, o.seed, o.conv);
}

/// Writes the ensemble s of o into f (the schema of docs/FORMAT.md).
inline void write_random_tensors(io::h5_file& f, const random_options& o, const random_sample& s) {
    f.set_attribute("dimension", std::int64_t(o.dim));
    f.set_attribute("convention", std::string(to_string(o.conv)));
    f.set_attribute("seed", std::int64_t(o.seed));
    f.set_attribute("per_delta", std::int64_t(o.per_delta));
    f.set_attribute("definition", "C = C_cubic + delta C_triclinic, N(0,1) entries, "
                                  "unit spectral norm; stable = all eigenvalues > 0");
    const std::vector<std::size_t> shape{s.delta.size(), std::size_t(o.per_delta)};
    const io::write_options z{4, {}};
    f.write_dataset("delta", s.delta);
    f.write_dataset("A_G", s.A_G.data(), shape, z);
    f.write_dataset("A_C", s.A_C.data(), shape, z);
    f.write_dataset("min_eigenvalue", s.min_eig.data(), shape, z);
    f.write_dataset("stable", s.stable.data(), shape, z);
}

} // namespace granvox::workflow
