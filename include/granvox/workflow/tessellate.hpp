/// @file tessellate.hpp  The tessellate workflow of `granvox tessellate` and
/// `granvox.tessellate`: a tessellation assembled from a voxel library (workflow/voxel_library.hpp)
/// by an assignment (homogeneous, layers or a map), its interior and some exterior vertices
/// freed, relaxed and measured (packing/tessellate.hpp, simulate_tessellation), compared with
/// the mean C of its voxels and flagged when it unjammed; its field table and its HDF5 group.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "granvox/core/clock.hpp"
#include "granvox/core/fields.hpp"
#include "granvox/core/parameter_error.hpp"
#include "granvox/io/atomic_write.hpp"
#include "granvox/io/fields.hpp"
#include "granvox/io/moduli_store.hpp"
#include "granvox/io/scene_record.hpp"
#include "granvox/tensor/report.hpp"
#include "granvox/workflow/measure_setup.hpp"
#include "granvox/workflow/minimizer_setup.hpp"
#include "granvox/workflow/packing_report.hpp"
#include "granvox/workflow/voxel_library.hpp"

namespace granvox::workflow {

/// A tessellation as a user names it: the library files (packings numbered from 0 across them),
/// n voxels per side, the expected dimension (0: the library's), the assignment ("homogeneous",
/// "layers" or a map of one library index per voxel, comma-separated) with its picks, the
/// vertices held ("exterior", the paper's, or "all"), the exterior vertices freed at random and
/// their seed, the FLEX plane, the measurement and the relaxation (damped Newton by default).
struct tessellate_setup {
    std::vector<std::string> library;
    int n = 2, dim = 0, free_exterior = 0;
    std::uint64_t seed = 0;
    std::string assign = "homogeneous", pick, plane_name = "xy", hold = "exterior";
    elastic::measure_params<double> m;
    minimizer_options relax{.name = "newton", .choice = {}};
};

/// Checks o (n in 1 .. 256, free_exterior >= 0, the FLEX plane) and parses its relaxation,
/// which the finite-strain measurement uses too; parameter_error names the parameter. The
/// assignment is checked against the library in tessellate_library.
inline void check_tessellate_setup(tessellate_setup& o) {
    if (o.library.empty())
        throw parameter_error("{library} names no file");
    if (o.n < 1 || o.n > 256)
        throw parameter_error("{n} must lie in 1 .. 256, got " + std::to_string(o.n));
    if (o.free_exterior < 0)
        throw parameter_error("{free_exterior} must be >= 0");
    if (tessellation_hold_names.parse_option("hold", o.hold) == tessellation_hold::all &&
        o.free_exterior > 0)
        throw parameter_error("{free_exterior} frees exterior vertices: it goes with {hold} "
                              "exterior, not all");
    finish_minimizer_options(o.relax);
    o.m.finite.relax = o.relax.choice;
    voxel_plane_names.parse_option("flex_plane", o.plane_name);
}

/// Comma-separated non-negative integers, given as parameter `option` (a name in braces).
inline std::vector<int> index_list(const std::string& option, const std::string& text) {
    if (!text.empty() && text.back() == ',')
        throw parameter_error(option + ": '" + text + "' ends with a comma");
    std::vector<int> out;
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, ',');) {
        std::size_t used = 0;
        int v = -1;
        try {
            v = std::stoi(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != item.size() || v < 0)
            throw parameter_error(option + ": '" + item + "' is not an index >= 0");
        out.push_back(v);
    }
    if (out.empty())
        throw parameter_error(option + " is empty");
    return out;
}

/// The library index of each voxel from the setup's assign and pick.
template <int D>
std::vector<int> assignment_of(const tessellate_setup& o, std::size_t library) {
    const int cells = lattice_cells<D>(o.n);
    std::vector<int> assign;
    if (o.assign == "homogeneous" || o.assign == "layers") {
        const auto pattern = tessellation_pattern_names.parse_option("assign", o.assign);
        const std::vector<int> pick =
            o.pick.empty() ? std::vector<int>{0, 1} : index_list("{pick}", o.pick);
        const bool layers = pattern == tessellation_pattern::layers;
        if (layers && pick.size() != 2)
            throw parameter_error("{assign} layers needs {pick} FIRST,SECOND (two indices)");
        if (!layers && !o.pick.empty() && pick.size() != 1)
            throw parameter_error("{assign} homogeneous takes one {pick} index");
        assign = tessellation_assignment<D>(pattern, o.n, pick[0], layers ? pick[1] : pick[0]);
    } else {
        if (!o.pick.empty())
            throw parameter_error("{pick} goes with {assign} homogeneous or layers, not a map");
        assign = index_list("{assign}", o.assign);
        if (int(assign.size()) != cells)
            throw parameter_error("{assign}: a map names one packing per voxel, " +
                                  std::to_string(cells) + " here, got " +
                                  std::to_string(assign.size()));
    }
    for (const int k : assign)
        if (std::size_t(k) >= library)
            throw parameter_error("packing " + std::to_string(k) + " is not in the library of " +
                                  std::to_string(library) + " packings (indices from 0)");
    return assign;
}

/// Writes a simulated tessellation to `out` as group 'tessellation' (a packing record with its
/// moduli, readable by granvox moduli --path tessellation) and the command's field table as
/// tessellation/<command>.
template <int D>
void write_tessellation(const std::string& out, const std::string& command,
                        const simulated_tessellation<D>& sim, const std::string& shape,
                        const std::string& plane, std::uint64_t seed,
                        const std::vector<field>& table, io::writer who = io::writer::child) {
    const auto& s = sim.scene;
    io::packing_record<D, double> rec;
    rec.positions =
        Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>>(sim.x.data(), D, s.size());
    rec.radius = s.radius();
    io::set_state_fields(rec, s, sim.x);
    rec.flex_plane = plane;
    rec.shape = shape;
    rec.potential = "harmonic";
    rec.seed = seed;
    rec.protocol_name = command;
    auto scene = sim.scene; // report_of builds its contact network on the scene
    rec.results = results_of(report_of(scene, sim.x, double(sim.relaxation.max_force),
                                       long(sim.relaxation.iterations), 0.0));
    io::write_h5_atomically(
        out, command,
        [&](io::h5_file& f) {
            io::write_packing(f, "tessellation", rec);
            io::h5_group group = f.open_group("tessellation");
            io::write_moduli<D>(group, sim.m);
            io::h5_group t = group.create_group(command);
            io::write_fields(t, table);
        },
        who);
}

/// What tessellate_library finds: the simulated tessellation, its field table (what it is, how
/// it relaxed, whether it unjammed, against C_ref) and the number of library packings.
template <int D>
struct tessellate_result {
    simulated_tessellation<D> sim;
    std::vector<field> table;
    std::size_t library = 0; ///< packings in the library
    int interior = 0;        ///< interior vertices of the mesh
    std::string shape;       ///< the voxel shape's name, as the first assigned packing's
};

/// The tessellation of setup o (checked by check_tessellate_setup) from its library: assembled,
/// freed, relaxed, measured, compared with the mean of its voxels. Throws parameter_error for an
/// assignment the library cannot serve, io::input_error for a library file that is not one.
template <int D>
tessellate_result<D> tessellate_library(const tessellate_setup& o) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto entries = read_library<D>(o.library);
    if (entries.empty())
        throw parameter_error("the library holds no packing");
    const auto assign = assignment_of<D>(o, entries.size());
    const std::vector<voxel_packing<D>> library = packings_of(entries);
    const auto& first = entries[std::size_t(assign[0])].record;
    const wall_form form = library_form(entries, assign);
    // The packing that sets the voxel (packing/tessellate.hpp: the scale rule) and the assigned.
    std::vector<int> used{int(scale_packing(library, assign))};
    used.insert(used.end(), assign.begin(), assign.end());
    library_shape(entries, used);
    const voxel_plane plane = voxel_plane_names.parse_option("flex_plane", o.plane_name);

    // Assemble, free the interior (and the drawn exterior) vertices, relax, measure.
    tessellation_settings<double> set;
    set.hold = tessellation_hold_names.parse_option("hold", o.hold);
    set.free_exterior = o.free_exterior;
    set.seed = o.seed;
    set.relax = o.relax.choice;
    set.measure = o.m;
    set.form = form;
    set.plane = plane;
    auto sim = simulate_tessellation(library, assign, o.n, set);
    const auto& s = sim.scene;
    const auto& rel = sim.relaxation;
    const auto& m = sim.m;
    const auto& loose = sim.unjammed;
    const double max_force = rel.max_force;

    // The reference: each voxel's packing alone in its (scaled) voxel with held walls; C_ref is
    // their mean over the voxels.
    const voigt_matrix<D, double> c_ref = tessellation_reference(library, assign, o.m, form);
    const tensor_report<double> ref = analyse<D, double>(c_ref, o.m.conv);
    const double difference = relative_difference(m.C(), c_ref);
    const auto ext = exterior_vertices(s.boundary().mesh());
    const int interior = int(std::count(ext.begin(), ext.end(), false));
    std::vector<std::int64_t> freed; // the exterior vertices freed, in vertex order
    for (std::size_t v = 0; v < ext.size(); ++v)
        if (ext[v] && s.boundary().free()[v])
            freed.push_back(std::int64_t(v));
    const double seconds = seconds_since(t0);

    // The tessellation's fields: what it is, how it relaxed, whether it unjammed, against C_ref.
    std::vector<field> table;
    {
        field_writer w(table);
        w.count("dimension", D);
        w.count("n", o.n);
        w.count("voxels", std::int64_t(assign.size()));
        w.count("grains", s.size());
        w.counts("assignment", assign);
        w.text("hold", o.hold);
        w.count("free_vertex_count", s.free_vertices());
        w.count("interior_vertices", interior);
        w.count("free_exterior", o.free_exterior);
        w.counts("freed_exterior_vertices", freed);
        w.count("seed", std::int64_t(o.seed));
        w.flag("relaxed", rel.converged());
        w.number("max_force", max_force);
        w.count("relax_iterations", rel.iterations);
        w.flag("unjammed", loose.has_value());
        w.text("unjammed_reason", loose.value_or(""));
        w.number("C_difference", difference);
        w.matrix("C_reference", c_ref);
        w.number("A_G_reference", ref.a.A_G);
        w.number("A_C_reference", ref.a.A_C);
        std::vector<std::string> sources;
        for (const int k : std::set<int>(assign.begin(), assign.end()))
            sources.push_back(std::to_string(k) + " " + entries[std::size_t(k)].file + ":" +
                              entries[std::size_t(k)].path);
        w.texts("library_packings", sources);
        w.number("voxel_fit", largest_fit(entries, assign));
        w.number("seconds", seconds);
    }
    const std::string shape = first.shape;
    return {std::move(sim), std::move(table), entries.size(), interior, shape};
}

/// The JSON report of `granvox tessellate --json`: the field table, the moduli's field table
/// and the file written (null when none).
template <int D>
nlohmann::json tessellate_report(const tessellate_result<D>& r, const std::string& out) {
    nlohmann::json j = io::to_json(r.table);
    j["command"] = "tessellate";
    j["moduli"] = io::to_json(elastic::fields(r.sim.m));
    j["out"] = out.empty() ? nlohmann::json(nullptr) : nlohmann::json(out);
    return j;
}

} // namespace granvox::workflow
