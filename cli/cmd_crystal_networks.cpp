/// @file cmd_crystal_networks.cpp  `granvox crystal-networks`: the spring networks of the cubic
/// crystals (paper Appendix D, Fig. 2a), each brought to a list of pressures and measured
/// (workflow/crystal_networks.hpp), beside the DFT tensors of the same crystals.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "command.hpp"
#include "granvox/workflow/crystal_networks.hpp"
#include "granvox/workflow/minimizer_setup.hpp"
#include "progress.hpp"

namespace granvox::cli {

int run_crystal_networks(std::span<char*> args) {
    return guarded("crystal-networks", [&] {
        po::options_description opts("options");
        workflow::crystal_networks_setup setup;
        workflow::minimizer_options relax;
        std::string bonds = "union", stiffness = "potential", conv = "paper", only;
        std::string pressures = "0,1e-7,1e-6,1e-5,1e-4,1e-3";
        opts.add_options()("help,h", "this text")("json", "the full report on stdout")(
            "structures", po::value(&setup.structures)->default_value(setup.structures),
            "crystal structures with their CrystalNN neighbour lists (docs/FORMAT.md)")(
            "dft", po::value(&setup.dft)->default_value("data/crystals_2015.json.gz"),
            "DFT database to compare with, crystal by crystal ('' for none)")(
            "bonds", po::value(&bonds)->default_value(bonds),
            "union | intersection of the per-site neighbour lists")(
            "stiffness", po::value(&stiffness)->default_value(stiffness),
            "potential (k = eps/r0^2, the paper's U = eps/2 (1 - r/r0)^2) | equal (one k)")(
            "copies", po::value(&setup.prm.copies)->default_value(setup.prm.copies),
            "supercell of copies^3 unit cells (paper: 2)")(
            "pressures", po::value(&pressures)->default_value(pressures),
            "target pressures in eps/<r0>^3, comma-separated (0: as built)")(
            "only", po::value(&only), "material ids, comma-separated (default: every crystal)")(
            "limit", po::value(&setup.limit)->default_value(setup.limit),
            "at most this many crystals (-1: all)")(
            "convention", po::value(&conv)->default_value(conv),
            "paper | engineering")("minimizer", po::value(&relax.name)->default_value(relax.name),
                                   "the enthalpy minimisation: fire2 | fire | lbfgs")(
            "tol", po::value(&relax.choice.force_tol)->default_value(relax.choice.force_tol),
            "max force component of the enthalpy minimisation")(
            "dt", po::value(&relax.choice.dt0)->default_value(relax.choice.dt0),
            "FIRE initial time step dt0")(
            "max-iterations",
            po::value(&relax.choice.max_iterations)->default_value(setup.prm.relax.max_iterations),
            "iteration cap of each enthalpy minimisation");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "crystal-networks",
                           "Springs along CrystalNN's bonds of each cubic crystal, rest lengths "
                           "the initial ones;\nC by linear response at each pressure (paper "
                           "Appendix D)."))
            return exit_ok;
        setup.prm.bonds = workflow::bond_rule_names.parse_option("bonds", bonds);
        setup.prm.stiffness = workflow::spring_rule_names.parse_option("stiffness", stiffness);
        setup.prm.conv = convention_names.parse_option("convention", conv);
        setup.prm.pressures = number_list("pressures", pressures);
        workflow::finish_minimizer_options(relax);
        setup.prm.relax = relax.choice;
        for (std::size_t start = 0; !only.empty();) {
            const std::size_t comma = only.find(',', start);
            setup.only.push_back(only.substr(start, comma - start));
            if (comma == std::string::npos)
                break;
            start = comma + 1;
        }
        const bool json = vm.count("json") > 0;
        progress bar("granvox crystal-networks", "networks", 0, 0, json);
        const nlohmann::json report =
            workflow::crystal_networks_report(setup, [&](std::size_t done, std::size_t total) {
                bar.detail(std::to_string(done) + "/" + std::to_string(total) + " networks");
            });
        bar.finish();
        if (json) {
            print_json(report);
            return exit_ok;
        }
        const auto& s = report["summary"];
        std::printf("%ld networks from %s (%s bonds, %s stiffness, %d^3 cells)\n",
                    s["networks"].get<long>(), setup.structures.c_str(), bonds.c_str(),
                    stiffness.c_str(), setup.prm.copies);
        for (const auto& [verdict, n] : s["verdicts"].items())
            std::printf("  %-18s %5ld\n", verdict.c_str(), n.get<long>());
        std::printf("floppy by Maxwell's count %ld, by geometry %ld; under pressure unstable %ld, "
                    "failed %ld\n",
                    s["floppy_by_counting"].get<long>(), s["floppy_by_geometry"].get<long>(),
                    s["unstable_under_pressure"].get<long>(),
                    s["failed_under_pressure"].get<long>());
        const auto number = [](const nlohmann::json& v) {
            return v.is_null() ? std::nan("") : v.get<double>();
        };
        const auto line = [&](const char* name, const std::string& p, const nlohmann::json& m) {
            std::printf("%-18s %10s %5ld %8.4f +- %6.4f %8.4f +- %6.4f\n", name, p.c_str(),
                        m["A_G"]["count"].get<long>(), number(m["A_G"]["mean"]),
                        number(m["A_G"]["std"]), number(m["A_C"]["mean"]), number(m["A_C"]["std"]));
        };
        std::printf("%-18s %10s %5s %18s %18s\n", "subset", "p", "count", "A_G", "A_C");
        for (const auto& [name, sub] : s["subsets"].items()) {
            for (const auto& r : sub["networks"])
                line(name.c_str(), shortest(r["target_pressure"].get<double>()), r);
            if (sub.contains("dft"))
                line(name.c_str(), "DFT", sub["dft"]);
        }
        std::printf(
            "largest change of a rigid network's A over the pressures: A_G %.3g, A_C %.3g\n",
            number(s["max_change_over_pressures_rigid"]["A_G"]),
            number(s["max_change_over_pressures_rigid"]["A_C"]));
        return exit_ok;
    });
}

} // namespace granvox::cli
