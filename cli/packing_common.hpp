/// @file packing_common.hpp  What `granvox jam`, `granvox minimize` and the other relaxing commands
/// share on the command line: the minimiser options and the printed report of a packing.
#pragma once

#include <chrono>
#include <string>

#include "command.hpp"
#include "granvox/core/clock.hpp"
#include "granvox/scene/periodic_scene.hpp"
#include "granvox/workflow/minimizer_setup.hpp"
#include "granvox/workflow/packing_report.hpp"

namespace granvox::cli {

using workflow::finish_minimizer_options;
using workflow::minimizer_options;
using workflow::packing_report;
using workflow::report_of;
using workflow::to_json;

/// Adds the minimiser options to `opts`; `prefix` starts each description ("finite: ").
inline void add_minimizer_options(po::options_description& opts, minimizer_options& m,
                                  const std::string& prefix = "", bool with_cap = false) {
    opts.add_options()("minimizer", po::value(&m.name)->default_value(m.name),
                       (prefix + minimize::method_names.choices()).c_str())(
        "tol",
        po::value(&m.choice.force_tol)
            ->default_value(m.choice.force_tol, shortest(m.choice.force_tol)),
        (prefix + "max force component of every minimisation").c_str())(
        "dt", po::value(&m.choice.dt0)->default_value(m.choice.dt0, shortest(m.choice.dt0)),
        (prefix + "FIRE initial time step dt0").c_str());
    if (with_cap)
        opts.add_options()(
            "max-iterations",
            po::value(&m.choice.max_iterations)->default_value(m.choice.max_iterations),
            (prefix + "iteration cap of every minimisation").c_str());
}

inline void print_report(const packing_report& r) {
    std::printf("N %ld  phi %.10f  p %.6e  max force %.3e  contacts %ld (isostatic %ld, "
                "excess %ld)  rattlers %ld  energy %.6e  iterations %ld  time %.3f s\n",
                r.n, r.phi, r.pressure, r.max_force, r.contacts, r.isostatic, r.excess, r.rattlers,
                r.energy, r.iterations, r.seconds);
    if (r.force_floor > 0)
        std::printf("max force criterion %.3e: --tol lies below the round-off floor of double "
                    "coordinates here "
                    "(docs/BENCHMARKS.md \"Jamming at scale\")\n",
                    r.force_floor);
}

} // namespace granvox::cli
