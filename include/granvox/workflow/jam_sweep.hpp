/// @file jam_sweep.hpp  The jam-and-sweep workflow of `granvox jam`, `granvox sweep`, `granvox
/// run` and `granvox.jam`: a bidisperse packing jammed in a periodic cell or a voxel, continued
/// through log-spaced pressures with the cell (voxel) shape fixed, each state's record (what
/// io::write_packing stores) and, for a measured sweep, its moduli.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "granvox/core/clock.hpp"
#include "granvox/core/failure.hpp"
#include "granvox/core/parameter_error.hpp"
#include "granvox/io/atomic_write.hpp"
#include "granvox/io/extxyz.hpp"
#include "granvox/io/moduli_store.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/model/registry.hpp"
#include "granvox/packing/jamming.hpp"
#include "granvox/packing/voxel_start.hpp"
#include "granvox/potential/names.hpp"
#include "granvox/workflow/boundary_setup.hpp"
#include "granvox/workflow/minimizer_setup.hpp"
#include "granvox/workflow/packing_report.hpp"

namespace granvox::workflow {

/// How a packing is made: the parameters common to jam, sweep and run.
struct jam_setup {
    int dim = 3, n = 0;
    double pressure = 0; ///< first (jamming) target pressure
    std::uint64_t seed = 1;
    /// The protocol: "fast" by default on every route (CLI, configuration, Python), the one of
    /// the same ensemble as the paper's at a fraction of its cost (docs/BENCHMARKS.md, "Do the
    /// protocols give the same ensemble?").
    std::string protocol = "fast", potential = "harmonic";
    minimizer_options m;
    boundary_options b;
    /// Called after every minimisation (jamming_params::observer): progress. Empty: none.
    std::function<void(const jamming_result<double>&)> observer;
};

/// Checks and parses the parameters of o that jam, sweep and run share (pressure, dimension, N,
/// boundary, minimiser, protocol, potential); parameter_error names the parameter. Every route
/// checks with this one function, so each gives the same message in its own spelling.
inline void check_jam_setup(jam_setup& o) {
    require_positive("pressure", o.pressure);
    if (o.dim != 2 && o.dim != 3)
        throw parameter_error("{dim} must be 2 or 3, got " + std::to_string(o.dim));
    if (o.n < 2 || o.n % 2)
        throw parameter_error("{n} must be an even number >= 2 (bidisperse), got " +
                              std::to_string(o.n));
    finish_boundary_options(o.b, o.dim);
    finish_minimizer_options(o.m);
    jamming_protocol_names.parse_option("protocol", o.protocol);
    if (o.protocol == "enthalpy" && !model::boundary_has_cell_scale(o.b.kind_name))
        throw parameter_error("{protocol} enthalpy needs {boundary} pbc (the cell's scale is its "
                              "degree of freedom); with walls use fast or paper");
    if (!names_potential(o.potential))
        throw parameter_error("{potential} must be " + potential_choices() + ", got '" +
                              o.potential + "'");
    if (!model::boundary_takes(o.b.kind_name, o.potential))
        throw parameter_error("{boundary} " + o.b.kind_name + " is built for the " +
                              model::boundary_potentials(o.b.kind_name) + " potential only");
}

/// Checks the sweep of a jam: `count` pressures (0 or 1: the jamming alone; K >= 2 from
/// o.pressure up to p_max).
inline void check_jam_sweep(const jam_setup& o, int count, double p_max) {
    if (count < 0 || (count > 1 && !(p_max > o.pressure)))
        throw parameter_error("{sweep} needs K >= 2 and {sweep_max} above {pressure}");
}

/// Calls f.template operator()<D, Potential>() for the dimension and potential of o (checked).
template <class F>
decltype(auto) with_dimension_and_potential(const jam_setup& o, F&& f) {
    return with_named_potential(o.potential, [&]<class P>() -> decltype(auto) {
        return o.dim == 2 ? f.template operator()<2, P>() : f.template operator()<3, P>();
    });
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
        rec.protocol["phi_start"] = prm.start_fraction(D);
    }
    rec.results = results_of(r);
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

/// Throws computation_failed when a relaxed state's overlaps exceed the grains' size
/// (packing_report::overlap_depth > max_overlap_depth): such a state is outside the model, not a
/// packing to measure.
inline void refuse_deep_overlaps(const packing_report& r, const std::string& which) {
    if (!(r.overlap_depth <= max_overlap_depth)) {
        char text[320];
        std::snprintf(text, sizeof text,
                      "%s at p = %.3g has overlaps deeper than the grains' size (overlap depth "
                      "%.3g of the smaller radius, phi = %.3g): outside the soft-sphere model; "
                      "choose a lower pressure",
                      which.c_str(), r.pressure, r.overlap_depth, r.phi);
        throw computation_failed(text);
    }
}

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
    refuse_deep_overlaps(rep, "the jammed state");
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
        refuse_deep_overlaps(rk, "sweep step " + std::to_string(k));
        visit(s, x, record_of(s, x, o, sp, rk, sp.target_pressure), rk);
    }
    return jr;
}

/// Jams a packing to o.pressure with protocol o.protocol in the boundary of o.b (see
/// jam_and_sweep_scene), started by the boundary's model.
template <int D, class Potential, class Visit>
jamming_result<double> jam_and_sweep(const jam_setup& o, int count, double p_max, Visit&& visit) {
    jamming_params<double> prm;
    prm.protocol = parse_jamming_protocol(o.protocol);
    prm.target_pressure = o.pressure;
    prm.minimiser = o.m.choice;
    prm.observer = o.observer;
    const auto radius = bidisperse_radii<double>(o.n);
    const double phi0 = prm.start_fraction(D);
    // The boundary's model starts the jamming (model/packing_boundaries.hpp); the setup's check
    // refused a potential it is not built for.
    return model::with_packing_boundary(o.b.kind_name, [&]<class M>() -> jamming_result<double> {
        if constexpr (model::builds_potential<M, Potential>) {
            auto [s, x] =
                M::template start<D, Potential>(radius, phi0, voxel_spec_of<D>(o.b), o.seed);
            return jam_and_sweep_scene(s, x, o, prm, count, p_max, visit);
        } else {
            throw parameter_error("{boundary} " + std::string(M::name) + " is built for the " +
                                  potential_choices<typename M::potentials>() + " potential only");
        }
    });
}

/// Checks the outputs of a jam before it runs: an extended XYZ file needs the HDF5 file beside it,
/// and each path must be writable and new unless `force` (io::check_new_output), so that a bad
/// path fails before the jamming rather than after it.
inline void check_jam_outputs(const std::string& out, const std::string& xyz, bool force) {
    if (!xyz.empty() && out.empty())
        throw parameter_error("{xyz} needs {out} (the extended XYZ goes beside the HDF5 file)");
    if (!out.empty())
        io::check_new_output(out, force);
    if (!xyz.empty())
        io::check_new_output(xyz, force, {out});
}

/// Writes the packings of one jam as `granvox jam` does: one packing as group "packing", a
/// sweep as "sweep/00", "sweep/01", ... of the HDF5 file `out` (written atomically), and, when
/// `xyz` is not empty, the first packing as extended XYZ. `who` writes the HDF5 file
/// (io::write_h5_atomically: a child process by default; an interpreter passes this_one).
template <int D>
void write_jam_outputs(const std::string& out, const std::string& xyz,
                       const std::vector<io::packing_record<D, double>>& records,
                       io::writer who = io::writer::child) {
    io::write_h5_atomically(
        out, "jam",
        [&](io::h5_file& f) {
            if (records.size() == 1) {
                io::write_packing(f, "packing", records.front());
            } else {
                for (std::size_t k = 0; k < records.size(); ++k)
                    io::write_packing(f, sweep_group(k), records[k]);
            }
        },
        who);
    if (!xyz.empty())
        io::write_extxyz(xyz, records.front());
}

/// One packing of a sweep: its record, report and target, and its moduli by linear response
/// (always) and by finite strain (when asked).
template <int D>
struct sweep_entry {
    io::packing_record<D, double> record;
    packing_report report;
    double target = 0;
    elastic::measurement<D, double> linear;
    std::optional<elastic::measurement<D, double>> finite;

    /// What a summary shows: finite when asked, else linear.
    const elastic::measurement<D, double>& shown() const { return finite ? *finite : linear; }
};

/// jam_and_sweep of o through `count` pressures up to p_max, with C measured by mod (linear
/// response always, finite strain too when mod.method is finite) at every packing; calls
/// visit(entry) for each in order. Throws as jam_and_sweep when a step fails.
template <int D, class Potential, class Visit>
void measured_sweep(const jam_setup& o, int count, double p_max,
                    const elastic::measure_params<double>& mod, Visit&& visit) {
    elastic::measure_params<double> lin = mod, fin = mod;
    lin.method = elastic::method::linear;
    fin.method = elastic::method::finite;
    jam_and_sweep<D, Potential>(o, count, p_max,
                                [&](auto& s, const Eigen::VectorXd& x,
                                    io::packing_record<D, double> rec, const packing_report& rep) {
                                    sweep_entry<D> e;
                                    e.target = rec.protocol.at("target_pressure");
                                    e.record = std::move(rec);
                                    e.report = rep;
                                    e.linear = elastic::measure(s, x, lin);
                                    if (mod.method == elastic::method::finite)
                                        e.finite = elastic::measure(s, x, fin);
                                    visit(std::move(e));
                                });
}

/// Writes entry e as the packing group `path` of f, its moduli in `path`/moduli/<method>.
template <int D>
void write_sweep_entry(io::h5_file& f, const std::string& path, const sweep_entry<D>& e) {
    io::write_packing(f, path, e.record);
    io::h5_group g = f.open_group(path);
    io::write_moduli<D>(g, e.linear);
    if (e.finite)
        io::write_moduli<D>(g, *e.finite);
}

} // namespace granvox::workflow
