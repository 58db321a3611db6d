/// @file jam_common.hpp  What `granvox jam`, `granvox sweep` and `granvox run` share on the
/// command line: the jam-and-sweep workflow (workflow/jam_sweep.hpp) and the progress text of a
/// jamming under way.
#pragma once

#include <cstdio>
#include <string>

#include "boundary_common.hpp"
#include "granvox/workflow/jam_sweep.hpp"
#include "moduli_common.hpp"
#include "packing_common.hpp"

namespace granvox::cli {

using workflow::check_jam_setup;
using workflow::check_jam_sweep;
using workflow::jam_and_sweep;
using workflow::jam_setup;
using workflow::jamming_failure;
using workflow::measured_sweep;
using workflow::sweep_entry;
using workflow::sweep_group;
using workflow::with_dimension_and_potential;
using workflow::write_jam_outputs;
using workflow::write_sweep_entry;

/// The state of a jamming under way, as progress shows it.
inline std::string jamming_detail(const jamming_result<double>& r) {
    char text[160];
    std::snprintf(text, sizeof text, "minimisation %ld: phi %.6f, p %.3e, %ld iterations", r.steps,
                  r.phi, r.pressure, r.minimizer_iterations);
    return text;
}

} // namespace granvox::cli
