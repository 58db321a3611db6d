/// @file cmd_random.cpp  `granvox random-tensors`: M random cubic+triclinic tensors per delta
/// over log-spaced delta (paper Appendix E, Fig. 2a shaded regions), A_G, A_C and stability to
/// HDF5 (schema in docs/FORMAT.md).
#include <cmath>
#include <cstdio>
#include <string>

#include "command.hpp"
#include "granvox/workflow/random_tensors.hpp"

namespace granvox::cli {

int run_random_tensors(std::span<char*> args) {
    return guarded("random-tensors", [&] {
        po::options_description opts("options");
        workflow::random_options o;
        std::string& out = o.out;
        opts.add_options()("help,h", "this text")("json", "machine-readable summary on stdout")(
            "dim", po::value(&o.dim)->default_value(o.dim), "dimension, 2 or 3")(
            "per-delta", po::value(&o.per_delta)->default_value(o.per_delta),
            "tensors per delta (M)")("deltas", po::value(&o.n_delta)->default_value(o.n_delta),
                                     "number of log-spaced deltas")(
            "delta-min", po::value(&o.dmin)->default_value(o.dmin),
            "smallest delta")("delta-max", po::value(&o.dmax)->default_value(o.dmax),
                              "largest delta")("seed", seed_option(o.seed), "random seed (>= 0)")(
            "convention", po::value(&o.conv_name)->default_value(o.conv_name),
            "shear-probe normalisation: engineering | paper")("out", po::value(&out)->required(),
                                                              "output HDF5 file")(
            "force", "overwrite an existing output file");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "random-tensors",
                           "C = C_cubic + delta C_triclinic, entries N(0,1), unit spectral "
                           "norm;\ndelta -> 0 is cubic (2D: square), delta -> inf triclinic."))
            return exit_ok;
        o.force = vm.count("force") > 0;
        workflow::check_random_options(o);
        const workflow::random_sample s = workflow::draw_random_tensors(o);
        write_h5_atomically(out, "random-tensors",
                            [&](io::h5_file& f) { workflow::write_random_tensors(f, o, s); });

        nlohmann::json rows = nlohmann::json::array();
        for (std::size_t i = 0; i < s.delta.size(); ++i) {
            const auto b = std::size_t(o.per_delta) * i, e = b + std::size_t(o.per_delta);
            long n_stable = 0;
            for (std::size_t k = b; k < e; ++k)
                n_stable += s.stable[k];
            rows.push_back({{"delta", s.delta[i]},
                            {"stable_fraction", double(n_stable) / double(o.per_delta)},
                            {"median_A_G_stable",
                             io::json_number(workflow::stable_median(s.A_G, s.stable, b, e))},
                            {"median_A_C_stable",
                             io::json_number(workflow::stable_median(s.A_C, s.stable, b, e))}});
        }
        const double total = double(s.delta.size()) * double(o.per_delta);
        if (vm.count("json")) {
            print_json({{"command", "random-tensors"},
                        {"dimension", o.dim},
                        {"convention", to_string(o.conv)},
                        {"tensors", total},
                        {"seconds_generate", s.t_generate},
                        {"seconds_analyse", s.t_analyse},
                        {"out", out},
                        {"deltas", rows}});
        } else {
            std::printf(
                "%.0f tensors (D = %d) -> %s\ngenerate %.3f s, analyse %.3f s "
                "(%.1f ns per tensor)\nmedians over the stable tensors\n%12s %8s %12s %12s\n",
                total, o.dim, out.c_str(), s.t_generate, s.t_analyse, 1e9 * s.t_analyse / total,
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
