/// @file packing_report.hpp  The measured state of a relaxed packing (fraction, pressure,
/// energy, force, contacts, rattlers, the isostatic count and the effort it took), as `granvox
/// jam` prints it, its JSON and records store it and `granvox.jam` returns it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "granvox/analysis/contacts.hpp"
#include "granvox/io/fields.hpp"
#include "granvox/io/packing.hpp"

namespace granvox::workflow {

/// The largest overlap_depth a relaxed state may have: 1, a grain's centre at its partner's
/// surface. Harmonic grains reach it between p = 0.1 and 1 in units eps / sigma_s^D (2D N = 16,
/// `granvox jam --protocol fast`: depth 0.41 at p = 0.1, phi = 1.09; 1.33 at p = 1, phi = 2.71).
inline constexpr double max_overlap_depth = 1.0;

/// Measured state of a packing, as printed and stored.
struct packing_report {
    long n = 0;
    double phi = 0, pressure = 0, energy = 0, max_force = 0;
    /// 0, or the force criterion met instead of --tol, which lay below the round-off floor of
    /// double coordinates (jamming_result::force_floor).
    double force_floor = 0;
    long contacts = 0, rattlers = 0, isostatic = 0, excess = 0;
    /// The deepest overlap, sigma_ij - |r_ij| (a wall: R_i - distance to the wall), in units of
    /// the smaller radius of the pair: at 1 a grain's centre reaches its partner's surface or
    /// the wall. Beyond, the grains overlap by more than their size, outside the soft-sphere
    /// model (contact forces of overlaps small against the grains): see max_overlap_depth.
    double overlap_depth = 0;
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
    // From the contact's own overlap delta (energy/contact.hpp): a pair's depth is delta sigma_ij,
    // a wall's delta R_i with the signed distance (a centre past the wall has delta > 1).
    const auto& radius = s.radius();
    for (const auto& c : s.contacts(x)) {
        const double ri = double(radius[c.i]), delta = double(c.overlap);
        const double depth =
            c.wall() ? delta
                     : delta * (ri + double(radius[c.j])) / std::min(ri, double(radius[c.j]));
        r.overlap_depth = std::max(r.overlap_depth, depth);
    }
    r.iterations = iterations;
    r.seconds = seconds;
    return r;
}

/// The record's results of report r: what was measured, counts as integers.
inline std::map<std::string, io::record_scalar> results_of(const packing_report& r) {
    return {{"phi", r.phi},
            {"pressure", r.pressure},
            {"energy", r.energy},
            {"max_force", r.max_force},
            {"force_floor", r.force_floor},
            {"contacts", std::int64_t(r.contacts)},
            {"rattlers", std::int64_t(r.rattlers)},
            {"isostatic_contacts", std::int64_t(r.isostatic)},
            {"excess_contacts", std::int64_t(r.excess)},
            {"overlap_depth", r.overlap_depth},
            {"iterations", std::int64_t(r.iterations)}};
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
            {"overlap_depth", io::json_number(r.overlap_depth)},
            {"iterations", r.iterations},
            {"seconds", r.seconds}};
}

} // namespace granvox::workflow
