/// @file cmd_moduli.cpp  `granvox moduli`: the elastic modulus tensor of a stored packing (linear
/// response or the paper's finite strains), its spectrum and anisotropy; optionally stored back
/// into the packing file as <path>/moduli/<method>.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "moduli_common.hpp"
#include "packing_scene.hpp"

namespace granvox::cli {

namespace {

struct moduli_cli {
    std::string in, path;
    int dim = 0; ///< 0: whatever the file holds
    bool json = false, store = false;
    elastic::measure_params<double> m;
    minimizer_options relax; ///< finite: the relaxation after each strain
};

template <class Scene, class Record, int D = Scene::dim>
int moduli_run(const moduli_cli& o, Scene& s, const Eigen::VectorXd& x, const Record& rec,
               const std::string& path) {
    io::require_force_balance(s, x, o.m.balance_tol, o.in, path, workflow::balance_why);
    const auto r = elastic::measure(s, x, o.m);

    const std::string stored = o.store ? store_moduli<D>(o.in, path, r) : std::string();
    if (o.json) {
        nlohmann::json j = to_json(r);
        j["command"] = "moduli";
        j["in"] = o.in;
        j["path"] = path;
        j["model"] = io::model_name(rec);
        j["potential"] = rec.potential;
        j["boundary"] = rec.boundary;
        j["stored"] = stored.empty() ? nlohmann::json(nullptr) : nlohmann::json(stored);
        print_json(j);
    } else {
        std::printf("# granvox moduli: %s, %s '%s' (%s potential, %s)\n", o.in.c_str(),
                    io::model_name(rec).c_str(), path.c_str(), rec.potential.c_str(),
                    rec.boundary.c_str());
        print_moduli(r);
        if (!stored.empty())
            std::printf("stored: %s:/%s\n", o.in.c_str(), stored.c_str());
    }
    return exit_ok;
}

} // namespace

int run_moduli(std::span<char*> args) {
    return guarded("moduli", [&] {
        moduli_cli o;
        moduli_names names;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout");
        add_stored_packing_options(opts, o.in, o.path, o.dim);
        add_moduli_options(
            opts, names, o.m,
            "linear (linear response) | finite (paper: strain, relax, difference)",
            "stress (slope of the grains' stress, the paper's) | energy (Hessian of the relaxed "
            "total energy, the walls' shape energy included)");
        opts.add_options()(
            "balance-tol", po::value(&o.m.balance_tol)->default_value(o.m.balance_tol),
            "flag the packing (not ok) when its max |dU/dx| exceeds this: linear response holds "
            "at force balance only")(
            "hessian-eigenvalues", po::value(&o.m.linear.hessian_eigenvalues)->default_value(0),
            "number of smallest Hessian eigenvalues to report (a diagnostic; costs several "
            "times C)")("out", po::bool_switch(&o.store),
                        "store the result into the input file as <path>/moduli/<method>");
        add_minimizer_options(opts, o.relax, "finite: ");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "moduli"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        finish_moduli_options(names, o.m);
        finish_minimizer_options(o.relax);
        o.m.finite.relax = o.relax.choice;

        // Check --dim (io::with_stored_model, first), read everything, then close the file before a
        // possible --out rewrites it.
        return io::with_stored_model(
            o.in, o.path, o.dim,
            [&](auto& s, const Eigen::VectorXd& x, const auto& rec, const std::string& path) {
                return moduli_run(o, s, x, rec, path);
            });
    });
}

} // namespace granvox::cli
