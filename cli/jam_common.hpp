/// @file jam_common.hpp  What `granvox jam` and `granvox sweep` share: jamming a bidisperse
/// packing in a periodic cell or a voxel, continuing it through log-spaced pressures with the
/// cell (voxel) shape fixed, and the packing record that io::write_packing stores.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "boundary_common.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/packing/jamming.hpp"
#include "granvox/packing/voxel_start.hpp"
#include "granvox/potential/names.hpp"
#include "packing_common.hpp"

namespace granvox::cli {

/// How a packing is made: the options common to jam and sweep.
struct jam_setup {
    int dim = 3, n = 0;
    double pressure = 0; ///< first (jamming) target pressure
    std::uint64_t seed = 1;
    std::string protocol = "paper", potential = "harmonic";
    minimizer_options m;
    boundary_options b;
    /// Called after every minimisation (jamming_params::observer): progress. Empty: none.
    std::function<void(const jamming_result<double>&)> observer;
};

/// The state of a jamming under way, as progress shows it.
inline std::string jamming_detail(const jamming_result<double>& r) {
    char text[160];
    std::snprintf(text, sizeof text, "minimisation %ld: phi %.6f, p %.3e, %ld iterations", r.steps,
                  r.phi, r.pressure, r.minimizer_iterations);
    return text;
}

/// Checks and parses the options of o that jam and sweep share (dimension, N, boundary,
/// minimiser, protocol, potential); a usage error (exit 2) names the option. The Python module
/// checks its keyword arguments with this same function, so both give the same messages.
inline void check_jam_setup(jam_setup& o) {
    if (o.dim != 2 && o.dim != 3)
        throw usage_error("--dim must be 2 or 3, got " + std::to_string(o.dim));
    if (o.n < 2 || o.n % 2)
        throw usage_error("--n must be an even number >= 2 (bidisperse), got " +
                          std::to_string(o.n));
    finish_boundary_options(o.b, o.dim);
    finish_minimizer_options(o.m);
    parse_option(jamming_protocol_names, "--protocol", o.protocol);
    if (o.protocol == "enthalpy" && o.b.kind != boundary_kind::pbc)
        throw usage_error("--protocol enthalpy needs --boundary pbc (the cell's scale is its "
                          "degree of freedom); with walls use fast or paper");
    if (!names_potential(o.potential))
        throw usage_error("--potential must be " + potential_choices() + ", got '" + o.potential +
                          "'");
}

/// Calls f.template operator()<D, Potential>() for the dimension and potential of o (checked).
template <class F>
decltype(auto) with_dimension_and_potential(const jam_setup& o, F&& f) {
    if (o.potential == "harmonic")
        return o.dim == 2 ? f.template operator()<2, harmonic>()
                          : f.template operator()<3, harmonic>();
    return o.dim == 2 ? f.template operator()<2, hertzian>() : f.template operator()<3, hertzian>();
}

/// The record of the relaxed state (s, x) reached with jamming parameters prm at target p_target.
template <class Scene>
io::packing_record<Scene::dim, double>
record_of(Scene& s, const Eigen::VectorXd& x, const jam_setup& o, const jamming_params<double>& prm,
          const packing_report& r, double p_target) {
    constexpr int D = Scene::dim;
    io::packing_record<D, double> rec;
    set_boundary_fields(rec, s, x, o.b);
    rec.seed = o.seed;
    rec.protocol_name = std::string(to_string(prm.protocol));
    rec.protocol = {{"target_pressure", p_target},
                    {"pressure_tolerance", prm.tolerance},
                    {"force_tolerance", o.m.choice.force_tol},
                    {"dt0", o.m.choice.dt0}};
    if (prm.protocol == jamming_protocol::enthalpy) {
        rec.protocol["phi_quench"] = D == 2 ? prm.quench_phi_2d : prm.quench_phi_3d;
        rec.protocol["cell_scale"] = prm.cell_scale;
    } else {
        rec.protocol["growth"] =
            prm.protocol == jamming_protocol::paper ? prm.growth : prm.fast_growth;
        rec.protocol["phi_start"] = prm.protocol == jamming_protocol::paper
                                        ? prm.phi_start
                                        : (D == 2 ? prm.fast_phi_start_2d : prm.fast_phi_start_3d);
    }
    rec.results = {{"phi", r.phi},
                   {"pressure", r.pressure},
                   {"energy", r.energy},
                   {"max_force", r.max_force},
                   {"force_floor", r.force_floor},
                   {"contacts", double(r.contacts)},
                   {"rattlers", double(r.rattlers)},
                   {"isostatic_contacts", double(r.isostatic)},
                   {"iterations", double(r.iterations)}};
    return rec;
}

/// Target pressure k of a sweep of `count` log-spaced pressures from p0 to p_max (k = 0: p0).
inline double sweep_pressure(double p0, double p_max, int k, int count) {
    return count <= 1 ? p0 : p0 * std::pow(p_max / p0, double(k) / double(count - 1));
}

/// Group name of sweep entry k: "sweep/00", "sweep/01", ...
inline std::string sweep_group(std::size_t k) {
    char name[32];
    std::snprintf(name, sizeof name, "sweep/%02zu", k);
    return name;
}

/// A jamming or sweep step that did not converge, with how its last minimisation ended
/// (minimize::status::stalled when the stall test or another lack of progress stopped it).
struct jamming_failure : computation_failed {
    jamming_failure(const std::string& what, minimize::status s)
        : computation_failed(what + (s == minimize::status::stalled
                                         ? " (no progress within the stall window; a stall "
                                           "of the scene's minimisation within the round-off "
                                           "floor of double coordinates would have been "
                                           "accepted: docs/BENCHMARKS.md \"Stall test\")"
                                         : "")),
          status(s) {}
    minimize::status status;
};

/// Jams the packing (s, x) with prm, then (count >= 2) compresses it with the cell (voxel) shape
/// fixed to the log-spaced targets sweep_pressure(o.pressure, p_max, k, count), k = 1 ...
/// count - 1, each reached from the state before by the jamming protocol's own steps (paper Sec.
/// II B: grow and shrink with successively smaller increments; the fast protocol's Newton steps;
/// the enthalpy minimisation without the quench). Flexible walls jam with every vertex free and
/// are then held (the paper's FLEX protocol). Calls visit(scene, x, record, report) on every
/// relaxed state, in order; returns the jamming result of the first state. Throws
/// jamming_failure when a jamming or sweep step fails.
template <class Scene, class Visit>
jamming_result<double> jam_and_sweep_scene(Scene& s, Eigen::VectorXd& x, const jam_setup& o,
                                           const jamming_params<double>& prm, int count,
                                           double p_max, Visit&& visit) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto jr = jam(s, x, prm);
    if (!jr.converged)
        throw jamming_failure("jamming failed: " + jr.diagnosis, jr.minimizer_status);
    if constexpr (Scene::has_vertices)
        if (s.free_vertices() > 0)
            x = s.hold_vertices(x);
    packing_report rep = report_of(s, x, jr.max_force, jr.minimizer_iterations, seconds_since(t0));
    rep.force_floor = jr.force_floor;
    visit(s, x, record_of(s, x, o, prm, rep, o.pressure), rep);
    // A floor met instead of the force criterion (jamming_result::force_floor) stays the
    // criterion of the sweep steps, which would otherwise each stall there again.
    double force_floor = jr.force_floor;

    // Pressure sweep with the cell shape fixed: log-spaced targets from the jamming pressure
    // upward.
    for (int k = 1; k < count; ++k) {
        // From a jammed state, with the same protocol (the enthalpy protocol needs a periodic
        // cell; walls take the fast protocol's steps).
        jamming_params<double> sp = prm;
        if (prm.protocol == jamming_protocol::enthalpy && Scene::has_vertices)
            sp.protocol = jamming_protocol::fast;
        sp.enthalpy_quench = false;
        sp.target_pressure = sweep_pressure(o.pressure, p_max, k, count);
        sp.minimiser.force_tol = std::max(sp.minimiser.force_tol, force_floor);
        const auto t1 = std::chrono::steady_clock::now();
        const auto r = jam(s, x, sp);
        if (!r.converged)
            throw jamming_failure("sweep step " + std::to_string(k) + " failed: " + r.diagnosis,
                                  r.minimizer_status);
        force_floor = std::max(force_floor, r.force_floor);
        packing_report rk = report_of(s, x, r.max_force, r.minimizer_iterations, seconds_since(t1));
        rk.force_floor = force_floor;
        visit(s, x, record_of(s, x, o, sp, rk, sp.target_pressure), rk);
    }
    return jr;
}

/// Jams a packing to o.pressure with protocol o.protocol in the boundary of o.b (see
/// jam_and_sweep_scene). Walls are built for the harmonic potential only.
template <int D, class Potential, class Visit>
jamming_result<double> jam_and_sweep(const jam_setup& o, int count, double p_max, Visit&& visit) {
    jamming_params<double> prm;
    prm.protocol = parse_jamming_protocol(o.protocol);
    prm.target_pressure = o.pressure;
    prm.minimiser = o.m.choice;
    prm.observer = o.observer;
    const auto radius = bidisperse_radii<double>(o.n);
    const double phi0 = prm.protocol == jamming_protocol::paper
                            ? prm.phi_start
                            : (D == 2 ? prm.fast_phi_start_2d : prm.fast_phi_start_3d);
    if (o.b.kind == boundary_kind::pbc) {
        const auto box = cube_for_fraction<D, double>(radius, phi0);
        Eigen::VectorXd x = random_positions<D, double>(box, o.n, o.seed);
        periodic_scene<D, Potential, double> s(box, radius);
        return jam_and_sweep_scene(s, x, o, prm, count, p_max, visit);
    }
    if constexpr (std::is_same_v<Potential, harmonic>) {
        const mat<D, double> shape = voxel_shape_matrix<D>(o.b);
        if (o.b.kind == boundary_kind::fix) {
            auto [s, x] = voxel_start<fixed_scene<D>>(radius, phi0, shape, o.seed, o.b.form);
            return jam_and_sweep_scene(s, x, o, prm, count, p_max, visit);
        }
        auto [s, x] =
            voxel_start<flexible_scene<D>>(radius, phi0, shape, o.seed, o.b.form, o.b.plane);
        return jam_and_sweep_scene(s, x, o, prm, count, p_max, visit);
    } else {
        throw usage_error("--boundary fix and flex are built for the " +
                          potential_choices<wall_potentials>() + " potential only");
    }
}

/// Writes the packings of one jam as `granvox jam` does: one packing as group "packing", a
/// sweep as "sweep/00", "sweep/01", ... of the HDF5 file `out` (written atomically), and, when
/// `xyz` is not empty, the first packing as extended XYZ.
template <int D>
void write_jam_outputs(const std::string& out, const std::string& xyz,
                       const std::vector<io::packing_record<D, double>>& records) {
    write_h5_atomically(out, "jam", [&](io::h5_file& f) {
        if (records.size() == 1) {
            io::write_packing(f, "packing", records.front());
        } else {
            for (std::size_t k = 0; k < records.size(); ++k)
                io::write_packing(f, sweep_group(k), records[k]);
        }
    });
    if (!xyz.empty())
        io::write_extxyz(xyz, records.front());
}

} // namespace granvox::cli
