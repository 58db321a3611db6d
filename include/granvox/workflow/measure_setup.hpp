/// @file measure_setup.hpp  A modulus measurement as a user names it (method, definition,
/// scheme, convention, factorisation by name; step, balance_tol, hessian_eigenvalues by value),
/// checked once into elastic::measure_params for the command line, Python and run
/// configurations.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "granvox/core/parameter_error.hpp"
#include "granvox/elastic/measurement.hpp"

namespace granvox::workflow {

/// Why a stored state off force balance is refused by `granvox moduli` and granvox.moduli
/// (io::require_force_balance), and how to accept it.
inline constexpr const char* balance_why =
    "C holds at force balance only; relax the packing first, or accept it with a larger "
    "{balance_tol}";

/// The modulus options as given (--method, --definition, --scheme, --convention,
/// --factorisation: names), parsed by finish_moduli_options.
struct moduli_names {
    std::string method = "linear", definition = "stress", scheme = "forward", convention = "paper",
                factorisation = "automatic";
};

/// Parses `names` into m and checks m's numbers (--step, --hessian-eigenvalues); parameter_error
/// names the parameter. moduli, sweep and the Python module all check with it.
inline void finish_moduli_options(const moduli_names& names, elastic::measure_params<double>& m) {
    m.method = elastic::method_names.parse_option("method", names.method);
    m.def = elastic::definition_names.parse_option("definition", names.definition);
    m.finite.scheme = elastic::difference_names.parse_option("scheme", names.scheme);
    m.conv = convention_names.parse_option("convention", names.convention);
    m.linear.factorisation =
        linalg::factorisation_names.parse_option("factorisation", names.factorisation);
    if (m.linear.factorisation == linalg::factorisation::supernodal &&
        !linalg::have_supernodal<double>)
        throw parameter_error("{factorisation} supernodal: this granvox was built without CHOLMOD "
                              "(install libsuitesparse-dev and reconfigure)");
    if (!(m.finite.gamma > 0) || !std::isfinite(m.finite.gamma)) {
        char text[64];
        std::snprintf(text, sizeof text, "{step} must be a positive strain, got %g",
                      m.finite.gamma);
        throw parameter_error(text);
    }
    if (!(m.balance_tol > 0) || !std::isfinite(m.balance_tol))
        throw parameter_error("{balance_tol} must be a positive force");
    if (m.linear.hessian_eigenvalues < 0)
        throw parameter_error("{hessian_eigenvalues} must be >= 0");
}

} // namespace granvox::workflow
