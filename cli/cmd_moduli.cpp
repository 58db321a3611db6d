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

template <class Scene, int D = Scene::dim>
int moduli_run(const moduli_cli& o, Scene& s, const Eigen::VectorXd& x,
               const io::packing_record<D, double>& rec, const std::string& path) {
    const auto r = elastic::measure(s, x, o.m);

    std::string stored;
    if (o.store) {
        update_h5_atomically(o.in, [&](io::h5_file& f) {
            io::h5_group g = f.open_group(path);
            write_moduli<D>(g, r);
        });
        stored = path + "/" + moduli_group(r.params.method);
    }
    if (o.json) {
        nlohmann::json j = to_json(r);
        j["command"] = "moduli";
        j["in"] = o.in;
        j["path"] = path;
        j["potential"] = rec.potential;
        j["boundary"] = rec.boundary;
        j["stored"] = stored.empty() ? nlohmann::json(nullptr) : nlohmann::json(stored);
        print_json(j);
    } else {
        std::printf("# granvox moduli: %s, packing '%s' (%s potential, %s)\n", o.in.c_str(),
                    path.c_str(), rec.potential.c_str(), rec.boundary.c_str());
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
        std::string method, scheme, def, conv, factor;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout");
        add_stored_packing_options(opts, o.in, o.path, o.dim);
        opts.add_options()("method", po::value(&method)->default_value("linear"),
                           "linear (linear response) | finite (paper: strain, relax, difference)")(
            "definition", po::value(&def)->default_value("stress"),
            "stress (slope of the stress, the paper's) | energy (Hessian of the relaxed energy)")(
            "step", po::value(&o.m.finite.gamma)->default_value(1e-9),
            "finite: strain step gamma")("scheme", po::value(&scheme)->default_value("forward"),
                                         "finite: forward (paper) | central differences")(
            "factorisation", po::value(&factor)->default_value("automatic"),
            "linear response: automatic | simplicial (Eigen LDL^T) | supernodal (CHOLMOD)")(
            "convention", po::value(&conv)->default_value("paper"),
            "anisotropy convention: paper | engineering")(
            "hessian-eigenvalues", po::value(&o.m.linear.hessian_eigenvalues)->default_value(4),
            "number of smallest Hessian eigenvalues to report")(
            "out", po::bool_switch(&o.store),
            "store the result into the input file as <path>/moduli/<method>");
        add_minimizer_options(opts, o.relax, "finite: ");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm,
                           "granvox moduli --in FILE.h5 [--path GROUP] [--method linear|finite] "
                           "[--step G] [--scheme forward|central] [--definition energy|stress] "
                           "[--tol F] [--json] [--out]"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        o.m.method = parse_moduli_method(method);
        o.m.def = parse_definition_option(def);
        o.m.finite.scheme = parse_scheme(scheme);
        o.m.conv = parse_convention(conv);
        o.m.linear.factorisation = parse_factorisation_option(factor);
        if (!(o.m.finite.gamma > 0) || !std::isfinite(o.m.finite.gamma)) {
            char text[64];
            std::snprintf(text, sizeof text, "--step must be a positive strain, got %g",
                          o.m.finite.gamma);
            throw usage_error(text);
        }
        finish_minimizer_options(o.relax);
        o.m.finite.relax = o.relax.choice;
        if (o.m.linear.hessian_eigenvalues < 0)
            throw usage_error("--hessian-eigenvalues must be >= 0");
        check_stored_packing_options(o.dim);

        // Read everything, then close the file before a possible --out rewrites it.
        return with_stored_packing(
            o.in, o.path, o.dim,
            [&](auto& s, const Eigen::VectorXd& x, const auto& rec, const std::string& path) {
                return moduli_run(o, s, x, rec, path);
            });
    });
}

} // namespace granvox::cli
