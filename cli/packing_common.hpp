/// @file packing_common.hpp  What `granvox jam` and `granvox minimize` share: potential and
/// minimizer choice, and the report of a relaxed packing.
#pragma once

#include <chrono>
#include <string>

#include "command.hpp"
#include "granvox/analysis/contacts.hpp"
#include "granvox/core/clock.hpp"
#include "granvox/minimize/choice.hpp"
#include "granvox/scene/periodic_scene.hpp"

namespace granvox::cli {

/// The minimiser options of every command that relaxes (--minimizer, --tol, --dt and, where
/// asked for, --max-iterations), parsed into one minimize::choice.
struct minimizer_options {
    std::string name = "fire2";      ///< --minimizer, one of minimize::method_names
    minimize::choice<double> choice; ///< set from name by finish_minimizer_options
};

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

/// Checks the parsed minimiser options and sets m.choice.which; a usage error otherwise.
inline void finish_minimizer_options(minimizer_options& m) {
    m.choice.which = parse_option(minimize::method_names, "--minimizer", m.name);
    if (!(m.choice.force_tol > 0) || !std::isfinite(m.choice.force_tol))
        throw usage_error("--tol must be positive");
    if (!(m.choice.dt0 > 0) || !std::isfinite(m.choice.dt0))
        throw usage_error("--dt must be positive");
    if (m.choice.max_iterations < 0)
        throw usage_error("--max-iterations must be >= 0");
}

/// Measured state of a packing, as printed and stored.
struct packing_report {
    long n = 0;
    double phi = 0, pressure = 0, energy = 0, max_force = 0;
    /// 0, or the force criterion met instead of --tol, which lay below the round-off floor of
    /// double coordinates (jamming_result::force_floor).
    double force_floor = 0;
    long contacts = 0, rattlers = 0, isostatic = 0, excess = 0;
    long iterations = 0;
    double seconds = 0;
};

template <class Scene>
packing_report report_of(Scene& s, const typename Scene::dof_vector& x, double max_force,
                         long iterations, double seconds) {
    auto net = contact_network_of(s, x);
    packing_report r;
    r.n = long(s.size());
    r.phi = double(s.packing_fraction(x));
    r.pressure = double(s.pressure(x));
    r.energy = double(s.energy(x));
    r.max_force = max_force;
    r.contacts = net.n_contacts;
    r.rattlers = net.n_rattlers;
    r.isostatic = net.isostatic_count();
    r.excess = net.excess();
    r.iterations = iterations;
    r.seconds = seconds;
    return r;
}

inline nlohmann::json to_json(const packing_report& r) {
    return {{"N", r.n},
            {"phi", io::json_number(r.phi)},
            {"pressure", io::json_number(r.pressure)},
            {"energy", io::json_number(r.energy)},
            {"max_force", io::json_number(r.max_force)},
            {"force_floor", io::json_number(r.force_floor)},
            {"contacts", r.contacts},
            {"rattlers", r.rattlers},
            {"isostatic_contacts", r.isostatic},
            {"excess_contacts", r.excess},
            {"iterations", r.iterations},
            {"seconds", r.seconds}};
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
