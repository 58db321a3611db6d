/// @file packing_report.hpp  The measured state of a relaxed packing (fraction, pressure,
/// energy, force, contacts, rattlers, the isostatic count and the effort it took), as `granvox
/// jam` prints it, its JSON and records store it and `granvox.jam` returns it.
#pragma once

#include <nlohmann/json.hpp>

#include "granvox/analysis/contacts.hpp"
#include "granvox/io/fields.hpp"

namespace granvox::workflow {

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

} // namespace granvox::workflow
