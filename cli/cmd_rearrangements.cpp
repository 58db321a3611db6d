/// @file cmd_rearrangements.cpp  `granvox rearrangements`: how far a stored packing can be
/// compressed or sheared before its contact network changes (the paper's Fig. 3): the options,
/// then the library's workflow (workflow/rearrangements.hpp) printed as text or JSON.
#include <cstdio>
#include <string>

#include "granvox/workflow/rearrangements.hpp"
#include "packing_common.hpp"
#include "packing_scene.hpp"

namespace granvox::cli {

namespace {

struct rearrangements_cli {
    std::string in, path;
    int dim = 0;
    bool json = false;
    workflow::rearrangement_setup setup;
    minimizer_options relax{.name = "newton", .choice = {}};
};

int rearrangements_run(const rearrangements_cli& o) {
    const auto r = workflow::rearrangements_of_stored(o.in, o.path, o.dim, o.setup);
    if (o.json) {
        nlohmann::json j = io::to_json(r.report.table);
        j["command"] = "rearrangements";
        j["in"] = o.in;
        j["path"] = r.group;
        print_json(j);
    } else {
        std::printf("# granvox rearrangements: %s, packing '%s' (%dD, %s), %s test\n", o.in.c_str(),
                    r.group.c_str(), r.dim, r.boundary.c_str(), o.setup.test.c_str());
        print_fields(r.report.table);
    }
    if (!r.report.ok) {
        std::fprintf(stderr, "granvox rearrangements: the %s test did not finish: %s\n",
                     o.setup.test.c_str(), r.report.diagnosis.c_str());
        return exit_failure;
    }
    return exit_ok;
}

} // namespace

int run_rearrangements(std::span<char*> args) {
    return guarded("rearrangements", [&] {
        rearrangements_cli o;
        auto& prm = o.setup.prm;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout");
        add_stored_packing_options(opts, o.in, o.path, o.dim);
        opts.add_options()("test", po::value(&o.setup.test)->default_value(o.setup.test),
                           "compress (pressure increments) | shear (simple shear, bisected)")(
            "threshold", po::value(&prm.threshold)->default_value(prm.threshold),
            "overlap above which a pair counts as a contact")(
            "increments", po::value(&prm.increments)->default_value(prm.increments),
            "compress: log-spaced pressure increments from --dp-min to --dp-max")(
            "dp-min", po::value(&prm.dp_min)->default_value(prm.dp_min),
            "compress: smallest increment")("dp-max",
                                            po::value(&prm.dp_max)->default_value(prm.dp_max),
                                            "compress: largest increment")(
            "shear", po::value(&o.setup.shear)->default_value(o.setup.shear),
            "shear: the component, xy (2D, 3D) | xz | yz (3D)")(
            "gamma-start", po::value(&prm.gamma_start)->default_value(prm.gamma_start),
            "shear: first strain, doubled until the contacts change")(
            "gamma-max", po::value(&prm.gamma_max)->default_value(prm.gamma_max),
            "shear: largest strain tried")("precision",
                                           po::value(&prm.precision)->default_value(prm.precision),
                                           "shear: relative width of the final bracket")(
            "hold", po::value(&o.setup.hold)->default_value(o.setup.hold),
            "shear: volume (simple shear, the paper's) | pressure (sheared quasi-statically at "
            "the packing's pressure)");
        add_minimizer_options(opts, o.relax, "relaxation of every state: ");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "rearrangements"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        finish_minimizer_options(o.relax);
        prm.relax = o.relax.choice;
        o.setup.hold_given = vm.count("hold") && !vm["hold"].defaulted();
        // rearrangements_of_stored checks the setup and --dim before it reads anything.
        return rearrangements_run(o);
    });
}

} // namespace granvox::cli
