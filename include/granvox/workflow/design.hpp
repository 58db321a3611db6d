/// @file design.hpp  The design workflow of `granvox design` and `granvox.design`: the search of
/// a voxel library's assignments (workflow/voxel_library.hpp) for the tessellation with the
/// largest A_G or A_C or the C closest to a target (packing/design.hpp: a surrogate search, a
/// sample that measures the surrogate, a refinement on full simulations), its field table and
/// the best design stored as a tessellation.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "granvox/core/clock.hpp"
#include "granvox/core/fields.hpp"
#include "granvox/core/parameter_error.hpp"
#include "granvox/packing/design.hpp"
#include "granvox/tensor/report.hpp"
#include "granvox/workflow/minimizer_setup.hpp"
#include "granvox/workflow/tessellate.hpp"
#include "granvox/workflow/voxel_library.hpp"

namespace granvox::workflow {

/// A design search as a user names it: the library files, the expected dimension (0: the
/// library's), the designs listed (top), the objective ("A_G", "A_C" or "target") and its target
/// ("C11=v,..."), the FLEX plane, the anisotropy convention, the search's parameters (prm:
/// n, populations, generations, candidates, sample, seeds, freed exterior vertices,
/// positive_definite) and the relaxation of every simulation (damped Newton by default).
struct design_setup {
    std::vector<std::string> library;
    int dim = 0, top = 5;
    std::string objective = "A_G", target, plane_name = "xy", convention = "paper";
    design_params<double> prm;
    minimizer_options relax{.name = "newton", .choice = {}};
};

/// Checks o (n in 1 .. 8, populations above the elite, generations, candidates, sample, top and
/// free_exterior in range, the convention, the relaxation) and parses what it names;
/// parameter_error names the parameter. The objective and target are checked in design_library,
/// which knows the dimension.
inline void check_design_setup(design_setup& o) {
    auto& p = o.prm;
    if (o.library.empty())
        throw parameter_error("{library} names no file");
    if (p.n < 1 || p.n > 8)
        throw parameter_error("{n} must lie in 1 .. 8, got " + std::to_string(p.n));
    if (p.surrogate.population <= p.surrogate.elite || p.refine.population <= p.refine.elite)
        throw parameter_error("{population} and {refine_population} must be >= " +
                              std::to_string(p.refine.elite + 1) + " (the " +
                              std::to_string(p.refine.elite) +
                              " fittest carried over, and at least one child)");
    if (p.surrogate.generations < 0 || p.refine.generations < 0)
        throw parameter_error("{generations} and {refine_generations} must be >= 0");
    if (p.candidates < 1 || p.sample < 0 || o.top < 0 || p.sim.free_exterior < 0 ||
        p.exhaustive < 0)
        throw parameter_error(
            "{candidates} must be >= 1; {sample}, {top}, {free_exterior}, {exhaustive} >= 0");
    p.goal.conv = convention_names.parse_option("convention", o.convention);
    finish_minimizer_options(o.relax);
    p.sim.relax = o.relax.choice;
}

/// The target of a design, "C11=v,C44=w,...": Voigt indices from 1, one digit each.
template <int D>
moduli_target target_of(const std::string& text) {
    moduli_target t;
    if (!text.empty() && text.back() == ',')
        throw parameter_error("{target}: '" + text + "' ends with a comma");
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, ',');) {
        const auto eq = item.find('=');
        const bool named = eq == 3 && item[0] == 'C' && item[1] >= '1' &&
                           item[1] < char('1' + voigt_size<D>) && item[2] >= '1' &&
                           item[2] < char('1' + voigt_size<D>);
        std::size_t used = 0;
        double v = 0;
        try {
            v = named ? std::stod(item.substr(4), &used) : 0.0;
        } catch (const std::exception&) {
            used = 0;
        }
        if (!named || used == 0 || 4 + used != item.size() || !std::isfinite(v))
            throw parameter_error("{target}: '" + item +
                                  "' is not C<m><n>=<value> with m, n in 1.." +
                                  std::to_string(voigt_size<D>) + " (" + std::to_string(D) + "D)");
        t.entries.push_back({item[1] - '1', item[2] - '1'});
        t.values.push_back(v);
    }
    try {
        check_target<D>(t);
    } catch (const std::invalid_argument& e) {
        throw parameter_error(std::string("{target}: ") + e.what());
    }
    return t;
}

/// The fields of one candidate, each name prefixed.
template <int D>
void candidate_fields(field_writer& w, const std::string& prefix,
                      const design_candidate<D, double>& c, convention conv) {
    const auto tess = analyse<D, double>(c.C_tess, conv);
    w.counts((prefix + "_assignment").c_str(), c.assign);
    w.number((prefix + "_score").c_str(), c.truth);
    w.number((prefix + "_surrogate_score").c_str(), c.surrogate);
    w.number((prefix + "_A_G").c_str(), tess.a.A_G);
    w.number((prefix + "_A_C").c_str(), tess.a.A_C);
    w.number((prefix + "_G_DC").c_str(), tess.a.G_DC);
    w.number((prefix + "_min_eigenvalue").c_str(), tess.min_eigenvalue);
    w.flag((prefix + "_unjammed").c_str(), c.unjammed.has_value());
    w.number((prefix + "_C_difference").c_str(), relative_difference(c.C_tess, c.C_ref));
}

inline void accuracy_fields(field_writer& w, const std::string& prefix,
                            const surrogate_accuracy& a) {
    w.count((prefix + "_simulated").c_str(), a.simulated);
    w.count((prefix + "_compared").c_str(), a.compared);
    w.count((prefix + "_unjammed").c_str(), a.unjammed);
    w.number((prefix + "_rank_correlation").c_str(), a.rank_correlation);
    w.number((prefix + "_median_C_error").c_str(), a.median_C_error);
    w.number((prefix + "_max_C_error").c_str(), a.max_C_error);
    w.number((prefix + "_median_score_error").c_str(), a.median_score_error);
}

/// What design_library finds: the search's report, its field table, and what storing the best
/// design needs (the library and the voxel shape's name).
template <int D>
struct design_result {
    design_report<D, double> search;
    std::vector<field> table;
    std::vector<voxel_packing<D>> library;
    design_params<double> prm; ///< as searched (the library's wall form and the plane set)
    std::string shape;
};

/// The design search of setup o (checked by check_design_setup); progress(p) is called as it
/// goes (design_search). Throws parameter_error for an objective or target that cannot be
/// searched, io::input_error for a library file that is not one.
template <int D>
design_result<D> design_library(const design_setup& o,
                                const std::function<void(const design_progress&)>& progress = {}) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto entries = read_library<D>(o.library);
    if (entries.empty())
        throw parameter_error("the library holds no packing");
    design_params<double> prm = o.prm;
    std::vector<int> all(entries.size());
    std::iota(all.begin(), all.end(), 0);
    prm.sim.form = library_form(entries, all);
    library_shape(entries, all);
    prm.sim.plane = voxel_plane_names.parse_option("flex_plane", o.plane_name);
    prm.goal.objective = design_objective_names.parse_option("objective", o.objective);
    if (prm.goal.objective == design_objective::target) {
        if (o.target.empty())
            throw parameter_error("{objective} target needs {target} C<m><n>=<value>,...");
        prm.goal.target = target_of<D>(o.target);
    } else if (!o.target.empty()) {
        throw parameter_error("{target} goes with {objective} target");
    }
    // Freed exterior vertices beyond the mesh's: refused now, not after the surrogate stage.
    tessellation_free_mask(tessellation_mesh<D, double>(entries[0].packing.h, prm.n),
                           prm.sim.free_exterior, prm.sim.seed);
    auto r = design_search(packings_of(entries), prm, progress);
    const double seconds = seconds_since(t0);
    const convention conv = prm.goal.conv;

    std::vector<field> table;
    {
        field_writer w(table);
        w.count("dimension", D);
        w.count("n", prm.n);
        w.count("voxels", lattice_cells<D>(prm.n));
        w.text("objective", o.objective);
        w.text("target", o.target);
        w.flag("positive_definite_only", prm.goal.positive_definite);
        w.count("free_exterior", prm.sim.free_exterior);
        w.count("seed", std::int64_t(prm.seed));
        w.count("library", r.library);
        w.count("usable_packings", std::int64_t(r.usable.size()));
        std::vector<std::int64_t> unusable; // unjammed alone in the voxel
        for (int k = 0, u = 0; k < r.library; ++k) {
            if (u < int(r.usable.size()) && r.usable[std::size_t(u)] == k)
                ++u;
            else
                unusable.push_back(k);
        }
        w.counts("unusable_packings", unusable);
        w.text("search", r.exhaustive ? "exhaustive" : "genetic");
        w.number("space", r.space);
        w.number("simulated_share", double(r.simulations) / r.space);
        w.number("voxel_fit", largest_fit(entries, all));
        w.count("surrogate_evaluations", r.surrogate_evaluations);
        w.count("simulations", r.simulations);
        w.count("unjammed", r.unjammed);
        w.count("unrelaxed", r.unrelaxed);
        candidate_fields<D>(w, "best", r.best, conv);
        w.matrix("best_C", r.best.C_tess);
        candidate_fields<D>(w, "homogeneous", r.best_homogeneous, conv);
        candidate_fields<D>(w, "surrogate_best", r.best_surrogate, conv);
        accuracy_fields(w, "sample", r.sample);
        accuracy_fields(w, "refined", r.candidates);
        std::vector<std::string> ranked;
        for (std::size_t k = 0; k < r.simulated.size() && int(k) < o.top; ++k) {
            char scores[96];
            std::snprintf(scores, sizeof scores, "%.17g (surrogate %.17g):", r.simulated[k].truth,
                          r.simulated[k].surrogate);
            std::string line_k = scores;
            for (const int a : r.simulated[k].assign)
                line_k += " " + std::to_string(a);
            ranked.push_back(line_k);
        }
        w.texts("top_designs", ranked);
        w.number("seconds_library", r.seconds_library);
        w.number("seconds_surrogate", r.seconds_surrogate);
        w.number("seconds_homogeneous", r.seconds_homogeneous);
        w.number("seconds_sample", r.seconds_sample);
        w.number("seconds_refine", r.seconds_refine);
        w.number("seconds_exhaustive", r.seconds_exhaustive);
        w.number("seconds", seconds);
    }
    return {std::move(r), std::move(table), packings_of(entries), prm, entries[0].record.shape};
}

/// Stores the best design of r in `out` as `granvox design --out` does: simulated again (the
/// search keeps its C, not its grains), written as write_tessellation's group 'tessellation'
/// with the design's field table.
template <int D>
void write_design(const std::string& out, const design_result<D>& r, const design_setup& o,
                  io::writer who = io::writer::child) {
    const auto sim =
        simulate_tessellation(scaled_library(r.library), r.search.best.assign, r.prm.n, r.prm.sim);
    write_tessellation(out, "design", sim, r.shape, o.plane_name, r.prm.sim.seed, r.table, who);
}

/// The JSON report of `granvox design --json`: the field table and the file written (null when
/// none).
inline nlohmann::json design_json(const std::vector<field>& table, const std::string& out) {
    nlohmann::json j = io::to_json(table);
    j["command"] = "design";
    j["out"] = out.empty() ? nlohmann::json(nullptr) : nlohmann::json(out);
    return j;
}

} // namespace granvox::workflow
