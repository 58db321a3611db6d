/// @file cmd_jam.cpp  `granvox jam`: a jammed bidisperse packing at a target pressure in a
/// periodic cell (paper Sec. II A), stored in HDF5; optionally the pressure sweep.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "jam_common.hpp"
#include "progress.hpp"

namespace granvox::cli {

namespace {

struct jam_options : jam_setup {
    int sweep = 0;
    double sweep_max = 1e-2;
    std::string out, xyz;
    bool json = false, force = false;
};

template <int D, class Potential>
int jam_run(const jam_options& o) {
    std::vector<std::pair<io::packing_record<D, double>, packing_report>> out;
    // Progress on stderr: the minimisation under way, and the pressures of a sweep.
    progress bar("granvox jam", "pressures", o.sweep > 1 ? std::size_t(o.sweep) : 0, 0, o.json);
    jam_setup setup = o;
    setup.observer = [&](const jamming_result<double>& r) { bar.detail(jamming_detail(r)); };
    const auto jr = jam_and_sweep<D, Potential>(setup, o.sweep, o.sweep_max,
                                                [&](auto&, const Eigen::VectorXd&,
                                                    io::packing_record<D, double> rec,
                                                    const packing_report& r) {
                                                    out.push_back({std::move(rec), r});
                                                    if (o.sweep > 1)
                                                        bar.step();
                                                });
    bar.clear();

    std::vector<io::packing_record<D, double>> records;
    for (const auto& e : out)
        records.push_back(e.first);
    write_jam_outputs(o.out, o.xyz, records);

    if (o.json) {
        nlohmann::json j = to_json(out.front().second);
        j["command"] = "jam";
        j["dimension"] = D;
        j["protocol"] = o.protocol;
        j["potential"] = o.potential;
        j["seed"] = o.seed;
        j["boundary"] = o.b.kind_name;
        j["target_pressure"] = o.pressure;
        j["minimisations"] = jr.steps;
        j["longest_stagnation"] = jr.longest_stagnation; // of the first jamming (stall test)
        j["out"] = o.out;
        if (o.sweep > 1) {
            nlohmann::json sw = nlohmann::json::array();
            for (const auto& [rec, r] : out) {
                nlohmann::json e = to_json(r);
                e["target_pressure"] = rec.protocol.at("target_pressure");
                sw.push_back(e);
            }
            j["sweep"] = sw;
        }
        print_json(j);
    } else {
        for (const auto& [rec, r] : out)
            print_report(r);
    }
    return exit_ok;
}

} // namespace

int run_jam(std::span<char*> args) {
    return guarded("jam", [&] {
        jam_options o;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "dim", po::value(&o.dim)->default_value(o.dim), "dimension, 2 or 3")(
            "n", po::value(&o.n)->required(), "number of grains (even: N/2 small, N/2 large)")(
            "pressure", po::value(&o.pressure)->required(), "target pressure p_t")(
            "seed", seed_option(o.seed), "random seed of the placement (>= 0)")(
            "protocol", po::value(&o.protocol)->default_value(o.protocol),
            jamming_protocol_names.choices().c_str())(
            "potential", po::value(&o.potential)->default_value(o.potential),
            "harmonic | hertzian")(
            "sweep", po::value(&o.sweep)->default_value(0),
            "also compress to K log-spaced pressures from p_t to --sweep-max (cell shape fixed)")(
            "sweep-max", po::value(&o.sweep_max)->default_value(1e-2),
            "last sweep pressure")("out", po::value(&o.out)->required(), "output HDF5 file")(
            "xyz", po::value(&o.xyz), "also write extended XYZ (OVITO) of the jammed packing")(
            "force", "overwrite existing output files");
        add_minimizer_options(opts, o.m);
        add_boundary_options(opts, o.b);
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "jam"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        check_jam_setup(o);
        check_jam_sweep(o, o.sweep, o.sweep_max);
        o.force = vm.count("force") > 0;
        workflow::check_jam_outputs(o.out, o.xyz, o.force);
        return with_dimension_and_potential(o, [&]<int D, class P>() { return jam_run<D, P>(o); });
    });
}

} // namespace granvox::cli
