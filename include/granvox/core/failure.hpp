/// @file failure.hpp  A computation that ran and did not succeed (a jamming whose minimisation
/// stalled, a sweep step that did not converge): not a bad parameter, not an internal error. The
/// command line exits 1 with its diagnosis; Python raises RuntimeError.
#pragma once

#include <stdexcept>

namespace granvox {

struct computation_failed : std::runtime_error {
    using std::runtime_error::runtime_error;
};

} // namespace granvox
