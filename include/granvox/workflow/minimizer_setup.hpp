/// @file minimizer_setup.hpp  The relaxation of a workflow as a user names it (minimizer, tol,
/// dt, max_iterations: options on the command line, keyword arguments in Python, fields of a
/// run configuration), checked once into one minimize::choice.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "granvox/core/parameter_error.hpp"
#include "granvox/minimize/choice.hpp"

namespace granvox::workflow {

/// The minimiser options of every command that relaxes (--minimizer, --tol, --dt and, where
/// asked for, --max-iterations), parsed into one minimize::choice.
struct minimizer_options {
    std::string name = "fire2";      ///< --minimizer, one of minimize::method_names
    minimize::choice<double> choice; ///< set from name by finish_minimizer_options
};

/// Checks the parsed minimiser options and sets m.choice.which; parameter_error otherwise.
inline void finish_minimizer_options(minimizer_options& m) {
    m.choice.which = minimize::method_names.parse_option("minimizer", m.name);
    require_positive("tol", m.choice.force_tol);
    require_positive("dt", m.choice.dt0);
    if (m.choice.max_iterations < 0)
        throw parameter_error("{max_iterations} must be >= 0");
}

} // namespace granvox::workflow
