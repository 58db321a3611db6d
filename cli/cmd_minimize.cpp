/// @file cmd_minimize.cpp  `granvox minimize`: relax a given configuration in a square/cubic
/// periodic box (the side-by-side input of the LAMMPS benchmark).
#include <cmath>
#include <cstdio>
#include <string>

#include "grain_lines.hpp"
#include "granvox/io/scene_record.hpp"
#include "packing_common.hpp"

namespace granvox::cli {

namespace {

template <int D>
int minimize_config(const std::vector<io::number_line>& lines, const std::string& name, double L,
                    const minimizer_options& m, bool json, const std::string& out) {
    const auto [x0, r] = grains_from_lines<D>(lines, name, L);
    Eigen::VectorXd x = x0;
    periodic_scene<D, harmonic, double> s(periodic<D, double>::cube(L), r);
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = minimize::run(s, x, m.choice);
    const double secs = seconds_since(t0);
    const packing_report rep = report_of(s, x, double(res.max_force), res.iterations, secs);
    if (!out.empty() && res.converged()) { // the minimised state as `jam --out` stores one
        io::packing_record<D, double> rec = io::record_of(s, x);
        rec.protocol_name = "minimize";
        rec.results = workflow::results_of(rep);
        write_h5_atomically(out, "minimize",
                            [&](io::h5_file& f) { io::write_packing(f, "packing", rec); });
    }
    if (json) {
        nlohmann::json j = to_json(rep);
        j["command"] = "minimize";
        j["dimension"] = D;
        j["minimizer"] = m.name;
        j["status"] = std::string(minimize::to_string(res.stat));
        j["evaluations"] = res.evaluations;
        j["tolerance"] = m.choice.force_tol;
        j["diagnosis"] = res.diagnosis;
        print_json(j);
    } else {
        print_report(rep);
        std::printf("status %s, %ld evaluations%s%s\n",
                    std::string(minimize::to_string(res.stat)).c_str(), res.evaluations,
                    res.diagnosis.empty() ? "" : ": ", res.diagnosis.c_str());
    }
    return res.converged() ? exit_ok : exit_failure;
}

} // namespace

int run_minimize(std::span<char*> args) {
    return guarded("minimize", [&] {
        po::options_description opts("options");
        std::string init, out;
        double L = 0;
        int dim = 0;
        minimizer_options m;
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "init", po::value(&init)->required(),
            "configuration: one grain a line, x y [z] radius; # comments (positions are "
            "minimised as their periodic images in [-L/2, L/2))")(
            "box", po::value(&L)->required(), "side L of the square/cubic periodic box")(
            "dim", po::value(&dim)->default_value(0), "dimension (default: from the columns)")(
            "out", po::value(&out),
            "also store the minimised packing (HDF5, group 'packing'; not when it fails)")(
            "force", "overwrite an existing output file");
        add_minimizer_options(opts, m, "", true);
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "minimize"))
            return exit_ok;
        if (!(L > 0) || !std::isfinite(L))
            throw usage_error("--box must be a positive side length");
        finish_minimizer_options(m);
        if (!out.empty())
            io::check_new_output(out, vm.count("force") > 0, {init});
        if (dim != 0 && dim != 2 && dim != 3)
            throw usage_error("--dim must be 2 or 3");
        io::input_file in(init);
        const auto lines = io::read_number_lines(in.stream(), in.name());
        dim = grain_lines_dimension(lines, in.name(), dim);
        const bool json = vm.count("json") > 0;
        return dim == 2 ? minimize_config<2>(lines, in.name(), L, m, json, out)
                        : minimize_config<3>(lines, in.name(), L, m, json, out);
    });
}

} // namespace granvox::cli
