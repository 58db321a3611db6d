/// @file cmd_sweep.cpp  `granvox sweep`: jam a packing at --pmin, compress it with the cell shape
/// fixed through K log-spaced pressures up to --pmax, and store every packing with its modulus
/// tensor (both definitions by linear response; by finite strains too when asked) in one HDF5 file.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "jam_common.hpp"
#include "progress.hpp"

namespace granvox::cli {

namespace {

struct sweep_options : jam_setup {
    int pressures = 30;
    double pmax = 1e-2;
    std::string out;
    bool json = false, finite = false;
    elastic::measure_params<double> mod;
};

template <int D, class Potential>
int sweep_run(const sweep_options& o) {
    std::vector<sweep_entry<D>> entries;
    const auto t0 = std::chrono::steady_clock::now();
    if (!o.json)
        std::printf(
            "# granvox sweep: %dD N %d seed %llu, %s, %d pressures %.3e ... %.3e (cell shape "
            "fixed), %s protocol, %s potential\n# moduli: %s%s; definition %s; %s convention; "
            "pN^2 with N = %d\n# %3s %13s %13s %8s %8s %11s %12s %12s %12s %13s%s\n",
            D, o.n, static_cast<unsigned long long>(o.seed), o.b.kind_name.c_str(), o.pressures,
            o.pressure, o.pmax, o.protocol.c_str(), o.potential.c_str(),
            o.finite ? "finite strain (shown) and linear response" : "linear response",
            o.finite ? "" : " (energy and stress definitions stored)",
            std::string(to_string(o.mod.def)).c_str(), std::string(to_string(o.mod.conv)).c_str(),
            o.n, "k", "p", "phi", "contacts", "rattlers", "pN^2", "G_DC", "A_G", "A_C",
            "min_eig(C)", o.finite ? "  finite_vs_linear" : "");
    // Progress on stderr: the pressures done, rate and time left, the minimisation under way.
    progress bar("granvox sweep", "pressures", std::size_t(o.pressures), 0, o.json);
    sweep_options setup = o;
    setup.observer = [&](const jamming_result<double>& r) { bar.detail(jamming_detail(r)); };
    measured_sweep<D, Potential>(setup, o.pressures, o.pmax, o.mod, [&](sweep_entry<D> e) {
        bar.clear();
        if (!o.json) {
            const auto& r = e.shown();
            const packing_report& rep = e.report;
            std::printf("  %3zu %13.6e %13.10f %8ld %8ld %11.4e %12.6e %12.6e %12.6e %13.6e",
                        entries.size(), rep.pressure, rep.phi, rep.contacts, rep.rattlers,
                        rep.pressure * double(o.n) * double(o.n), r.report.a.G_DC, r.report.a.A_G,
                        r.report.a.A_C, r.eigenvalues()[0]);
            if (e.finite)
                std::printf("  %.3e", e.finite->finite_vs_linear);
            for (const auto& f : r.flags)
                std::printf("  [%s]", f.c_str());
            std::printf("\n");
            std::fflush(stdout);
        }
        entries.push_back(std::move(e));
        bar.step();
    });

    write_h5_atomically(o.out, "sweep", [&](io::h5_file& f) {
        f.set_attribute("dimension", std::int64_t(D));
        f.set_attribute("n_grains", std::int64_t(o.n));
        f.set_attribute("n_pressures", std::int64_t(o.pressures));
        f.set_attribute("pmin", o.pressure);
        f.set_attribute("pmax", o.pmax);
        f.set_attribute("seed", std::int64_t(o.seed));
        f.set_attribute("protocol", o.protocol);
        f.set_attribute("potential", o.potential);
        f.set_attribute("definition", to_string(o.mod.def));
        f.set_attribute("convention", to_string(o.mod.conv));
        f.set_attribute("methods", o.finite ? "linear finite" : "linear");
        for (std::size_t k = 0; k < entries.size(); ++k)
            write_sweep_entry<D>(f, sweep_group(k), entries[k]);
    });

    if (o.json) {
        nlohmann::json list = nlohmann::json::array();
        for (std::size_t k = 0; k < entries.size(); ++k) {
            const auto& e = entries[k];
            const auto& r = e.shown();
            nlohmann::json j = to_json(e.report);
            j["k"] = k;
            j["group"] = sweep_group(k);
            j["target_pressure"] = e.target;
            j["pN2"] = e.report.pressure * double(o.n) * double(o.n);
            const auto table = elastic::fields(r);
            for (const char* key : {"G_DC", "A_G", "A_C", "A_U", "min_eigenvalue", "ok", "flags"})
                j[key] = io::to_json(*find_field(table, key));
            j["linear"] = to_json(e.linear);
            if (e.finite)
                j["finite"] = to_json(*e.finite);
            list.push_back(j);
        }
        print_json({{"command", "sweep"},
                    {"dimension", D},
                    {"N", o.n},
                    {"seed", o.seed},
                    {"boundary", o.b.kind_name},
                    {"protocol", o.protocol},
                    {"potential", o.potential},
                    {"method", o.finite ? "finite" : "linear"},
                    {"definition", to_string(o.mod.def)},
                    {"convention", to_string(o.mod.conv)},
                    {"pmin", o.pressure},
                    {"pmax", o.pmax},
                    {"out", o.out},
                    {"seconds", seconds_since(t0)},
                    {"sweep", list}});
    } else {
        std::printf("# %zu packings with moduli written to %s in %.3f s\n", entries.size(),
                    o.out.c_str(), seconds_since(t0));
    }
    return exit_ok;
}

} // namespace

int run_sweep(std::span<char*> args) {
    return guarded("sweep", [&] {
        sweep_options o;
        moduli_names names;
        o.pressure = 1e-7;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "dim", po::value(&o.dim)->default_value(3), "dimension, 2 or 3")(
            "n", po::value(&o.n)->required(), "number of grains (even: N/2 small, N/2 large)")(
            "seed", seed_option(o.seed),
            "random seed of the placement")("pressures", po::value(&o.pressures)->default_value(30),
                                            "K log-spaced pressures from --pmin to --pmax")(
            "pmin", po::value(&o.pressure)->default_value(1e-7),
            "first pressure (the packing is jammed there)")(
            "pmax", po::value(&o.pmax)->default_value(1e-2),
            "last pressure")("protocol", po::value(&o.protocol)->default_value(o.protocol),
                             "jamming protocol: paper | fast | enthalpy")(
            "potential", po::value(&o.potential)->default_value("harmonic"), "harmonic | hertzian");
        add_moduli_options(opts, names, o.mod,
                           "linear (linear response only) | finite (also the paper's finite "
                           "strains)",
                           "definition shown: stress (the paper's) | energy (both are stored)");
        opts.add_options()("out", po::value(&o.out)->required(),
                           "output HDF5 file")("force", "overwrite an existing output file");
        add_minimizer_options(opts, o.m);
        add_boundary_options(opts, o.b);
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "sweep"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        finish_moduli_options(names, o.mod);
        o.finite = o.mod.method == elastic::method::finite;
        if (o.pressures < 1)
            throw usage_error("--pressures must be >= 1");
        if (!(o.pressure > 0) || !std::isfinite(o.pressure))
            throw usage_error("--pmin must be a positive pressure");
        if (o.pressures > 1 && (!(o.pmax > o.pressure) || !std::isfinite(o.pmax)))
            throw usage_error("--pmax must be above --pmin");
        check_jam_setup(o);
        workflow::check_jam_outputs(o.out, "", vm.count("force") > 0);
        o.mod.finite.relax = o.m.choice; // finite-strain relaxations use the jamming settings
        return with_dimension_and_potential(o,
                                            [&]<int D, class P>() { return sweep_run<D, P>(o); });
    });
}

} // namespace granvox::cli
