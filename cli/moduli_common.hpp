/// @file moduli_common.hpp  What `granvox moduli` and `granvox sweep` share: the options of a
/// modulus measurement (elastic/measurement.hpp), its output as text, JSON or an HDF5 group, all
/// three generated from the measurement's field table (docs/FORMAT.md).
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "granvox/elastic/measurement.hpp"
#include "granvox/io/fields.hpp"
#include "granvox/io/packing.hpp"
#include "packing_common.hpp"

namespace granvox::cli {

/// The modulus options as given (--method, --definition, --scheme, --convention,
/// --factorisation: names), parsed by finish_moduli_options.
struct moduli_names {
    std::string method = "linear", definition = "stress", scheme = "forward", convention = "paper",
                factorisation = "automatic";
};

/// The modulus options, declared once for moduli, sweep and tessellate: --method, --definition,
/// --step, --scheme, --factorisation (where `factorisation`), --convention, with the defaults of
/// moduli_names and of m (--step: elastic::finite_strain_params::gamma, the paper's 1e-9).
/// `method_help` and `definition_help` say what the command does with the first two.
inline void add_moduli_options(po::options_description& opts, moduli_names& names,
                               elastic::measure_params<double>& m, const char* method_help,
                               const char* definition_help, bool factorisation = true) {
    opts.add_options()("method", po::value(&names.method)->default_value(names.method),
                       method_help)("definition",
                                    po::value(&names.definition)->default_value(names.definition),
                                    definition_help)(
        "step", po::value(&m.finite.gamma)->default_value(m.finite.gamma, shortest(m.finite.gamma)),
        "finite: strain step gamma")("scheme",
                                     po::value(&names.scheme)->default_value(names.scheme),
                                     "finite: forward (paper) | central differences");
    if (factorisation)
        opts.add_options()(
            "factorisation", po::value(&names.factorisation)->default_value(names.factorisation),
            "linear response: automatic | simplicial (Eigen LDL^T) | supernodal (CHOLMOD)");
    opts.add_options()("convention", po::value(&names.convention)->default_value(names.convention),
                       "anisotropy convention: paper | engineering");
}

/// Parses `names` into m and checks m's numbers (--step, --hessian-eigenvalues); a usage error
/// (exit 2) names the option. moduli, sweep and the Python module all check with it.
inline void finish_moduli_options(const moduli_names& names, elastic::measure_params<double>& m) {
    m.method = parse_option(elastic::method_names, "--method", names.method);
    m.def = parse_option(elastic::definition_names, "--definition", names.definition);
    m.finite.scheme = parse_option(elastic::difference_names, "--scheme", names.scheme);
    m.conv = parse_option(convention_names, "--convention", names.convention);
    m.linear.factorisation =
        parse_option(linalg::factorisation_names, "--factorisation", names.factorisation);
    if (m.linear.factorisation == linalg::factorisation::supernodal &&
        !linalg::have_supernodal<double>)
        throw usage_error("--factorisation supernodal: this granvox was built without CHOLMOD "
                          "(install libsuitesparse-dev and reconfigure)");
    if (!(m.finite.gamma > 0) || !std::isfinite(m.finite.gamma)) {
        char text[64];
        std::snprintf(text, sizeof text, "--step must be a positive strain, got %g",
                      m.finite.gamma);
        throw usage_error(text);
    }
    if (!(m.balance_tol > 0) || !std::isfinite(m.balance_tol))
        throw usage_error("--balance-tol must be a positive force");
    if (m.linear.hessian_eigenvalues < 0)
        throw usage_error("--hessian-eigenvalues must be >= 0");
}

/// The measurement of one packing as the CLI prints it.
template <int D>
using moduli_outcome = elastic::measurement<D, double>;

/// The text report: the field table, one field a line.
template <int D>
void print_moduli(const moduli_outcome<D>& r) {
    print_fields(elastic::fields(r));
}

/// The JSON report: the field table as one object.
template <int D>
nlohmann::json to_json(const moduli_outcome<D>& r) {
    return io::to_json(elastic::fields(r));
}

/// Name of the group that holds the moduli of one method, relative to the packing group.
inline std::string moduli_group(elastic::method m) {
    return "moduli/" + std::string(to_string(m));
}

/// Writes the outcome into `packing`/moduli/<method> (replacing an earlier one of that method).
template <int D>
void write_moduli(io::h5_group& packing, const moduli_outcome<D>& r) {
    const std::string name = moduli_group(r.params.method);
    if (packing.exists(name))
        packing.remove(name);
    io::h5_group g = packing.create_group(name);
    io::write_fields(g, elastic::fields(r));
}

/// Modifies the existing HDF5 file `path` without risking it: copies it to `path.partial`, lets
/// `fill` change the copy, and renames the copy over the original. On any failure the copy is
/// removed and the original is untouched.
template <class Fill>
void update_h5_atomically(const std::string& path, Fill&& fill) {
    const std::filesystem::path target(path), tmp(path + ".partial");
    std::error_code ec;
    std::filesystem::copy_file(target, tmp, std::filesystem::copy_options::overwrite_existing, ec);
    if (ec)
        throw io::output_error(path, "cannot copy to " + tmp.string() + ": " + ec.message());
    try {
        io::h5_file f(tmp, io::file_mode::read_write);
        fill(f);
        f.close();
    } catch (...) {
        std::filesystem::remove(tmp, ec);
        throw;
    }
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw io::output_error(path,
                               "cannot move " + tmp.string() + " into place: " + ec.message());
    }
}

/// Stores the outcome r of the packing at group `path` of `file` into that file as
/// <path>/moduli/<method> (update_h5_atomically); returns the group written.
template <int D>
std::string store_moduli(const std::string& file, const std::string& path,
                         const moduli_outcome<D>& r) {
    update_h5_atomically(file, [&](io::h5_file& f) {
        io::h5_group g = f.open_group(path);
        write_moduli<D>(g, r);
    });
    return path + "/" + moduli_group(r.params.method);
}

} // namespace granvox::cli
