/// @file clock.hpp  Wall-clock seconds, the one way the library, the CLI and the examples time
/// their work (steady_clock: monotonic, unaffected by changes of the system time).
#pragma once

#include <chrono>

namespace granvox {

/// Seconds elapsed since t0.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace granvox
