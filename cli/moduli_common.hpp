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
#include "granvox/io/moduli_store.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/workflow/measure_setup.hpp"
#include "packing_common.hpp"

namespace granvox::cli {

using workflow::finish_moduli_options;
using workflow::moduli_names;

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

using io::store_moduli;
using io::write_moduli;

} // namespace granvox::cli
