/// @file cmd_tessellation.cpp  The tessellation commands. `granvox tessellation --describe`: the
/// shared mesh of an n^D tessellation of voxels (boundary/wall_mesh.hpp) counted: vertices
/// (interior and exterior), faces, facets, edges (and those left without a spring by the FLEX
/// construction), hinges, and the facets shared by two voxels. `granvox tessellate`: a
/// tessellation assembled from a library of voxel packings (packing/tessellate.hpp), relaxed,
/// its C measured and compared with the mean of its voxels', unjamming flagged; stored in HDF5.
/// `granvox design`: the search of a library's assignments for the largest A_G or A_C or a target
/// C (packing/design.hpp), with a progress line on a terminal; the best design stored in HDF5.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "boundary_common.hpp"
#include "granvox/boundary/wall_mesh.hpp"
#include "granvox/energy/shape_term.hpp"
#include "granvox/packing/design.hpp"
#include "granvox/packing/tessellate.hpp"
#include "granvox/potential/names.hpp"
#include "granvox/tensor/report.hpp"
#include "moduli_common.hpp"
#include "progress.hpp"

namespace granvox::cli {

namespace {

struct tessellation_options {
    int dim = 3, n = 2;
    bool json = false;
    boundary_options b;
};

template <int D>
int describe(const tessellation_options& o) {
    const mat<D, double> h = voxel_shape_matrix<D>(o.b);
    const auto m = tessellation_mesh<D, double>(h, o.n);
    const auto shape = wall_shape<D, double>::flex(m, o.b.plane);
    const auto exterior = exterior_vertices(m);
    const int interior = int(std::count(exterior.begin(), exterior.end(), false));
    const int springless = int(std::count(shape.spring.begin(), shape.spring.end(), false));
    const std::vector<int> uses = facet_uses(m);
    const int shared = int(std::count(uses.begin(), uses.end(), 2));
    const Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>> p(m.vertex[0].data(), D,
                                                                       m.vertices());
    const double volume = enclosed_volume(m, p);
    const char* facet_name = D == 3 ? "triangles" : "segments";
    if (o.json) {
        print_json({{"command", "tessellation"},
                    {"dimension", D},
                    {"n", o.n},
                    {"angles", o.b.angle_values},
                    {"flex_plane", D == 3 ? o.b.plane_name : std::string("")},
                    {"voxels", int(m.cells.size())},
                    {"vertices", m.vertices()},
                    {"interior_vertices", interior},
                    {"exterior_vertices", m.vertices() - interior},
                    {"faces", m.faces()},
                    {"facets", int(m.facets.size())},
                    {"shared_facets", shared},
                    {"edges", int(m.edges.size())},
                    {"springless_edges", springless},
                    {"hinges", int(m.hinges.size())},
                    {"volume", volume}});
    } else {
        std::printf("# granvox tessellation: %d^%d voxels, %dD, angles", o.n, D, D);
        for (const double a : o.b.angle_values)
            std::printf(" %g", a);
        std::printf("\nvoxels             %zu\n", m.cells.size());
        std::printf("vertices           %d (interior %d, exterior %d)\n", m.vertices(), interior,
                    m.vertices() - interior);
        std::printf("faces              %d\n", m.faces());
        std::printf("%-18s %zu (%d shared by two voxels)\n", facet_name, m.facets.size(), shared);
        std::printf("edges              %zu (%d without a spring: diagonals of the %s faces)\n",
                    m.edges.size(), springless, D == 3 ? o.b.plane_name.c_str() : "(none: 2D)");
        std::printf("hinges             %zu (%s)\n", m.hinges.size(),
                    D == 3 ? "one per face, about its diagonal" : "the corners of each voxel");
        std::printf("volume             %.15g\n", volume);
    }
    return exit_ok;
}

struct tessellate_options {
    std::vector<std::string> library;
    int n = 2, dim = 0, free_exterior = 0;
    std::uint64_t seed = 0;
    std::string assign = "homogeneous", pick, out, plane_name = "xy";
    bool json = false;
    elastic::measure_params<double> m;
    minimizer_options relax;
};

/// One library entry: where it came from, its record, and the voxel packing it gives (a FIX
/// voxel's own; a FLEX voxel relaxed out of shape re-seated in the parallelepiped nearest to its
/// walls, reseat_voxel, fit its vertices' largest distance from that parallelepiped).
template <int D>
struct library_entry {
    std::string file, path;
    io::packing_record<D, double> record;
    voxel_packing<D> packing;
    double fit = 0;
};

/// The packing groups of a file written by granvox jam ("packing") or sweep ("sweep/<k>").
inline std::vector<std::string> packing_paths(const io::h5_file& f, const std::string& file) {
    if (f.is_group("packing"))
        return {"packing"};
    if (f.is_group("sweep")) {
        std::vector<std::string> out;
        for (const auto& k : f.open_group("sweep").member_names())
            out.push_back("sweep/" + k);
        if (!out.empty())
            return out;
    }
    throw io::input_error(file, "no voxel packings (no group 'packing' or 'sweep': written by "
                                "granvox jam or sweep with --boundary fix?)");
}

/// The wall form of a library record; input_error if it names none.
template <int D>
wall_form record_form(const std::string& file, const io::packing_record<D, double>& r) {
    try {
        return wall_form_names.parse(r.wall_form);
    } catch (const std::invalid_argument&) {
        throw io::input_error(file, "unknown wall_form '" + r.wall_form + "'");
    }
}

/// Every packing of the library files, checked: walled, harmonic, one voxel whose vertices are
/// the corners of its edge matrix (a FIX voxel, or a FLEX one whose walls kept that shape) or
/// lie within voxel_fit_tolerance of the smallest radius of a parallelepiped (a FLEX voxel
/// relaxed in its walls: it fills that parallelepiped).
template <int D>
std::vector<library_entry<D>> read_library(const std::vector<std::string>& files) {
    std::vector<library_entry<D>> out;
    for (const auto& file : files) {
        io::h5_file f(file, io::file_mode::read_only);
        for (const auto& path : packing_paths(f, file)) {
            library_entry<D> e{file, path, io::read_packing<D, double>(f, path), {}, 0};
            const auto& r = e.record;
            const std::string where = "packing '" + path + "'";
            if (r.boundary != "fix" && r.boundary != "flex")
                throw io::input_error(file, where + " has boundary '" + r.boundary +
                                                "': a tessellation is built from voxel packings "
                                                "(--boundary fix or flex)");
            if (!names_potential<wall_potentials>(r.potential))
                throw io::input_error(file, where + ": walls are built for the " +
                                                potential_choices<wall_potentials>() +
                                                " potential only");
            if (r.lattice != 1)
                throw io::input_error(file, where + " is a tessellation, not a voxel");
            const auto mesh = voxel_mesh<D, double>(r.cell);
            if (r.vertices.cols() != mesh.vertices())
                throw io::input_error(file, where + " has " + std::to_string(r.vertices.cols()) +
                                                " wall vertices, a voxel " +
                                                std::to_string(mesh.vertices()));
            double off = 0; // the largest distance of a wall vertex from its corner
            for (int v = 0; v < mesh.vertices(); ++v)
                off = std::max(off, (r.vertices.col(v) - mesh.vertex[std::size_t(v)]).norm());
            if (off <= 1e-9 * r.cell.norm()) {
                // a FIX voxel, or a FLEX one whose walls kept their shape
                e.packing = {r.positions, r.radius, r.cell};
            } else {
                const double fit = fit_parallelepiped<D, double>(r.vertices).distance;
                const double tol = voxel_fit_tolerance * r.radius.minCoeff();
                if (!(fit <= tol))
                    throw io::input_error(
                        file,
                        where + ": its walls are not a parallelepiped (a vertex lies " +
                            std::to_string(off) + " from its corner and " + std::to_string(fit) +
                            " from the nearest parallelepiped, more than " + std::to_string(tol) +
                            ", a tenth of the smallest radius), so copies would not "
                            "share faces");
                auto seated = reseat_voxel<D, double>(r.positions, r.radius, r.vertices,
                                                      {.which = minimize::method::newton},
                                                      record_form(file, r));
                if (!seated.relaxation.converged())
                    throw io::input_error(file, where +
                                                    ": re-seated in the parallelepiped nearest to "
                                                    "its walls, it did not relax: " +
                                                    seated.relaxation.diagnosis);
                e.packing = std::move(seated.packing);
                e.fit = seated.fit.distance;
            }
            out.push_back(std::move(e));
        }
    }
    return out;
}

/// Comma-separated non-negative integers.
inline std::vector<int> index_list(const std::string& option, const std::string& text) {
    if (!text.empty() && text.back() == ',')
        throw usage_error(option + ": '" + text + "' ends with a comma");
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
            throw usage_error(option + ": '" + item + "' is not an index >= 0");
        out.push_back(v);
    }
    if (out.empty())
        throw usage_error(option + " is empty");
    return out;
}

/// The library's packings as voxel_packing.
template <int D>
std::vector<voxel_packing<D>> packings_of(const std::vector<library_entry<D>>& entries) {
    std::vector<voxel_packing<D>> out;
    for (const auto& e : entries)
        out.push_back(e.packing);
    return out;
}

/// The largest distance of a wall vertex of the library packings `used` from the parallelepiped
/// each fills (0 for FIX voxels).
template <int D>
double largest_fit(const std::vector<library_entry<D>>& entries, const std::vector<int>& used) {
    double out = 0;
    for (const int k : used)
        out = std::max(out, entries[std::size_t(k)].fit);
    return out;
}

/// The wall form shared by the library packings `used`; input_error if they differ.
template <int D>
wall_form library_form(const std::vector<library_entry<D>>& entries, const std::vector<int>& used) {
    const auto& first = entries[std::size_t(used[0])];
    for (const int k : used) {
        const auto& e = entries[std::size_t(k)];
        if (e.record.wall_form != first.record.wall_form)
            throw io::input_error(e.file,
                                  "packing '" + e.path + "' has wall form '" + e.record.wall_form +
                                      "', packing " + std::to_string(used[0]) + " '" +
                                      first.record.wall_form +
                                      "': the voxels of a tessellation share one wall form");
    }
    return record_form(first.file, first.record);
}

/// The library index of each voxel from --assign and --pick.
template <int D>
std::vector<int> assignment_of(const tessellate_options& o, std::size_t library) {
    const int cells = lattice_cells<D>(o.n);
    std::vector<int> assign;
    if (o.assign == "homogeneous" || o.assign == "layers") {
        const auto pattern = parse_option(tessellation_pattern_names, "--assign", o.assign);
        const std::vector<int> pick =
            o.pick.empty() ? std::vector<int>{0, 1} : index_list("--pick", o.pick);
        const bool layers = pattern == tessellation_pattern::layers;
        if (layers && pick.size() != 2)
            throw usage_error("--assign layers needs --pick FIRST,SECOND (two indices)");
        if (!layers && !o.pick.empty() && pick.size() != 1)
            throw usage_error("--assign homogeneous takes one --pick index");
        assign = tessellation_assignment<D>(pattern, o.n, pick[0], layers ? pick[1] : pick[0]);
    } else {
        if (!o.pick.empty())
            throw usage_error("--pick goes with --assign homogeneous or layers, not a map");
        assign = index_list("--assign", o.assign);
        if (int(assign.size()) != cells)
            throw usage_error("--assign: a map names one packing per voxel, " +
                              std::to_string(cells) + " here, got " +
                              std::to_string(assign.size()));
    }
    for (const int k : assign)
        if (std::size_t(k) >= library)
            throw usage_error("packing " + std::to_string(k) + " is not in the library of " +
                              std::to_string(library) + " packings (indices from 0)");
    return assign;
}

/// Writes a simulated tessellation to `out` as group 'tessellation' (a packing record with its
/// moduli, readable by granvox moduli --path tessellation) and the command's field table as
/// tessellation/<command>.
template <int D>
void write_tessellation(const std::string& out, const std::string& command,
                        const simulated_tessellation<D>& sim, const std::string& shape,
                        const std::string& plane, std::uint64_t seed, int free_exterior,
                        const std::vector<field>& table) {
    const auto& s = sim.scene;
    io::packing_record<D, double> rec;
    rec.positions =
        Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>>(sim.x.data(), D, s.size());
    rec.radius = s.radius();
    boundary_options b;
    b.plane_name = plane;
    b.shape_name = shape;
    set_boundary_fields(rec, s, sim.x, b);
    rec.potential = "harmonic";
    rec.seed = seed;
    rec.protocol_name = command;
    rec.protocol["free_exterior"] = free_exterior;
    rec.results["max_force"] = sim.relaxation.max_force;
    write_h5_atomically(out, command, [&](io::h5_file& f) {
        io::write_packing(f, "tessellation", rec);
        io::h5_group group = f.open_group("tessellation");
        write_moduli<D>(group, sim.m);
        io::h5_group t = group.create_group(command);
        io::write_fields(t, table);
    });
}

template <int D>
int tessellate_run(const tessellate_options& o) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto entries = read_library<D>(o.library);
    if (entries.empty())
        throw usage_error("the library holds no packing");
    const auto assign = assignment_of<D>(o, entries.size());
    const std::vector<voxel_packing<D>> library = packings_of(entries);
    const auto& first = entries[std::size_t(assign[0])].record;
    const wall_form form = library_form(entries, assign);
    const voxel_plane plane = parse_option(voxel_plane_names, "--flex-plane", o.plane_name);

    // Assemble, free the interior (and the drawn exterior) vertices, relax, measure.
    tessellation_settings<double> set;
    set.free_exterior = o.free_exterior;
    set.seed = o.seed;
    set.relax = o.relax.choice;
    set.measure = o.m;
    set.form = form;
    set.plane = plane;
    const auto sim = simulate_tessellation(library, assign, o.n, set);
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
    const double seconds = seconds_since(t0);

    // The tessellation's fields: what it is, how it relaxed, whether it unjammed, against C_ref.
    std::vector<field> table;
    {
        field_writer w(table);
        w.count("dimension", D);
        w.count("n", o.n);
        w.count("voxels", std::int64_t(assign.size()));
        w.count("grains", s.size());
        w.vector("assignment",
                 Eigen::Map<const Eigen::VectorXi>(assign.data(), Eigen::Index(assign.size())));
        w.count("free_vertices", s.free_vertices());
        w.count("interior_vertices", interior);
        w.count("free_exterior", o.free_exterior);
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
    if (!o.out.empty())
        write_tessellation(o.out, "tessellate", sim, first.shape, o.plane_name, o.seed,
                           o.free_exterior, table);
    if (o.json) {
        nlohmann::json j = io::to_json(table);
        j["command"] = "tessellate";
        j["moduli"] = to_json(m);
        j["out"] = o.out.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.out);
        print_json(j);
    } else {
        std::printf("# granvox tessellate: %d^%d voxels from %zu library packings, %d free "
                    "vertices (%d interior, %d exterior freed with seed %llu)\n",
                    o.n, D, entries.size(), s.free_vertices(), interior, o.free_exterior,
                    static_cast<unsigned long long>(o.seed));
        print_fields(table);
        std::printf("# the tessellation's moduli\n");
        print_moduli(m);
        if (!o.out.empty())
            std::printf("stored: %s:/tessellation\n", o.out.c_str());
    }
    return exit_ok;
}

struct design_options {
    std::vector<std::string> library;
    int dim = 0, top = 5;
    std::string objective = "A_G", target, out, plane_name = "xy", progress = "auto";
    bool json = false;
    design_params<double> prm;
    minimizer_options relax;
};

/// --target "C11=v,C44=w,...": Voigt indices from 1, one digit each.
template <int D>
moduli_target target_of(const std::string& text) {
    moduli_target t;
    if (!text.empty() && text.back() == ',')
        throw usage_error("--target: '" + text + "' ends with a comma");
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
            throw usage_error("--target: '" + item + "' is not C<m><n>=<value> with m, n in 1.." +
                              std::to_string(voigt_size<D>) + " (" + std::to_string(D) + "D)");
        t.entries.push_back({item[1] - '1', item[2] - '1'});
        t.values.push_back(v);
    }
    try {
        check_target<D>(t);
    } catch (const std::invalid_argument& e) {
        throw usage_error(std::string("--target: ") + e.what());
    }
    return t;
}

/// The progress of a search on one status line of stderr (a terminal only, unless --progress
/// always); a new line per stage.
class progress_line {
  public:
    explicit progress_line(bool on) : line_(on) {}

    void operator()(const design_progress& p) {
        if (!line_.on())
            return;
        if (p.stage != stage_) {
            line_.finish();
            stage_ = std::string(p.stage);
        }
        char text[160];
        std::snprintf(text, sizeof text,
                      "granvox design: %-11s %5ld/%-5ld best %-12.6g %8ld evaluated",
                      stage_.c_str(), p.step, p.steps, p.best, p.evaluations);
        line_.show(text);
    }
    void finish() { line_.finish(); }

  private:
    status_line line_;
    std::string stage_;
};

/// The fields of one candidate, each name prefixed.
template <int D>
void candidate_fields(field_writer& w, const std::string& prefix,
                      const design_candidate<D, double>& c, convention conv) {
    const auto tess = analyse<D, double>(c.C_tess, conv);
    w.vector((prefix + "_assignment").c_str(),
             Eigen::Map<const Eigen::VectorXi>(c.assign.data(), Eigen::Index(c.assign.size())));
    w.number((prefix + "_score").c_str(), c.truth);
    w.number((prefix + "_surrogate_score").c_str(), c.surrogate);
    w.number((prefix + "_A_G").c_str(), tess.a.A_G);
    w.number((prefix + "_A_C").c_str(), tess.a.A_C);
    w.number((prefix + "_G_DC").c_str(), tess.a.G_DC);
    w.number((prefix + "_min_eigenvalue").c_str(), tess.min_eigenvalue);
    w.flag((prefix + "_unjammed").c_str(), c.unjammed.has_value());
    w.number((prefix + "_C_difference").c_str(), relative_difference(c.C_tess, c.C_ref));
}

void accuracy_fields(field_writer& w, const std::string& prefix, const surrogate_accuracy& a) {
    w.count((prefix + "_simulated").c_str(), a.simulated);
    w.count((prefix + "_compared").c_str(), a.compared);
    w.count((prefix + "_unjammed").c_str(), a.unjammed);
    w.number((prefix + "_rank_correlation").c_str(), a.rank_correlation);
    w.number((prefix + "_median_C_error").c_str(), a.median_C_error);
    w.number((prefix + "_max_C_error").c_str(), a.max_C_error);
    w.number((prefix + "_median_score_error").c_str(), a.median_score_error);
}

template <int D>
int design_run(design_options o) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto entries = read_library<D>(o.library);
    if (entries.empty())
        throw usage_error("the library holds no packing");
    std::vector<int> all(entries.size());
    std::iota(all.begin(), all.end(), 0);
    o.prm.sim.form = library_form(entries, all);
    o.prm.sim.plane = parse_option(voxel_plane_names, "--flex-plane", o.plane_name);
    o.prm.goal.objective = parse_option(design_objective_names, "--objective", o.objective);
    if (o.prm.goal.objective == design_objective::target) {
        if (o.target.empty())
            throw usage_error("--objective target needs --target C<m><n>=<value>,...");
        o.prm.goal.target = target_of<D>(o.target);
    } else if (!o.target.empty()) {
        throw usage_error("--target goes with --objective target");
    }
    // Freed exterior vertices beyond the mesh's: refused now, not after the surrogate stage.
    tessellation_free_mask(tessellation_mesh<D, double>(entries[0].packing.h, o.prm.n),
                           o.prm.sim.free_exterior, o.prm.sim.seed);
    const bool show = o.progress == "always" || (o.progress == "auto" && isatty(fileno(stderr)));
    progress_line line(show);
    const auto r =
        design_search(packings_of(entries), o.prm, [&](const design_progress& p) { line(p); });
    line.finish();
    const double seconds = seconds_since(t0);
    const convention conv = o.prm.goal.conv;

    std::vector<field> table;
    {
        field_writer w(table);
        w.count("dimension", D);
        w.count("n", o.prm.n);
        w.count("voxels", lattice_cells<D>(o.prm.n));
        w.text("objective", o.objective);
        w.text("target", o.target);
        w.flag("positive_definite_only", o.prm.goal.positive_definite);
        w.count("free_exterior", o.prm.sim.free_exterior);
        w.count("seed", std::int64_t(o.prm.seed));
        w.count("library", r.library);
        w.count("usable_packings", std::int64_t(r.usable.size()));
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
            std::string line_k = std::to_string(r.simulated[k].truth) + " (surrogate " +
                                 std::to_string(r.simulated[k].surrogate) + "):";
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
        w.number("seconds", seconds);
    }
    if (!o.out.empty()) {
        // The best design again (the search keeps its C, not its grains): the same simulation.
        const auto sim = simulate_tessellation(scaled_library(packings_of(entries)), r.best.assign,
                                               o.prm.n, o.prm.sim);
        write_tessellation(o.out, "design", sim, entries[0].record.shape, o.plane_name,
                           o.prm.sim.seed, o.prm.sim.free_exterior, table);
    }
    if (o.json) {
        nlohmann::json j = io::to_json(table);
        j["command"] = "design";
        j["out"] = o.out.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.out);
        print_json(j);
    } else {
        std::printf("# granvox design: %d^%d voxels from %d library packings (%zu usable), "
                    "objective %s\n",
                    o.prm.n, D, r.library, r.usable.size(), o.objective.c_str());
        print_fields(table);
        if (!o.out.empty())
            std::printf("stored: %s:/tessellation\n", o.out.c_str());
    }
    return exit_ok;
}

} // namespace

int run_tessellation(std::span<char*> args) {
    return guarded("tessellation", [&] {
        tessellation_options o;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "describe", "count the elements of the tessellation's mesh")(
            "dim", po::value(&o.dim)->default_value(3), "dimension, 2 or 3")(
            "n", po::value(&o.n)->default_value(2), "voxels per side (1 to 256)")(
            "flex-plane", po::value(&o.b.plane_name)->default_value("xy"),
            "3D: the faces whose diagonals carry no spring: xy | xz | yz")(
            "shape", po::value(&o.b.shape_name)->default_value("cubic"),
            "voxel shape: cubic | rhombohedral | triclinic (3D)")(
            "angles", po::value(&o.b.angles), "voxel angles in degrees instead of --shape");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm,
                           "granvox tessellation --describe --dim D --n n [--shape S] "
                           "[--angles A,B,C] [--flex-plane xy|xz|yz] [--json]"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        if (!vm.count("describe"))
            throw usage_error("granvox tessellation needs --describe (what to do with the mesh)");
        if (o.dim != 2 && o.dim != 3)
            throw usage_error("--dim must be 2 or 3, got " + std::to_string(o.dim));
        if (o.n < 1 || o.n > 256)
            throw usage_error("--n must lie in 1 .. 256, got " + std::to_string(o.n));
        o.b.kind_name = "fix";
        finish_boundary_options(o.b, o.dim);
        return o.dim == 2 ? describe<2>(o) : describe<3>(o);
    });
}

/// The dimension of the first packing of the first library file, checked: 2 or 3, and
/// `expected` unless that is 0.
inline int library_dimension(const std::string& file, int expected) {
    io::h5_file f(file, io::file_mode::read_only);
    const auto paths = packing_paths(f, file);
    const int dim = int(f.open_group(paths.front()).attribute_int64("dimension"));
    if (expected != 0 && expected != dim)
        throw io::input_error(file, "holds " + std::to_string(dim) + "D packings, --dim asks for " +
                                        std::to_string(expected));
    if (dim != 2 && dim != 3)
        throw io::input_error(file, "has dimension " + std::to_string(dim) + " (expected 2 or 3)");
    return dim;
}

int run_tessellate(std::span<char*> args) {
    return guarded("tessellate", [&] {
        tessellate_options o;
        o.relax.name = "newton";
        moduli_names names;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "library", po::value(&o.library)->required()->composing(),
            "voxel packings written by granvox jam or sweep (--boundary fix); repeat for more "
            "files; packings are numbered from 0 across them in order")(
            "n", po::value(&o.n)->default_value(2),
            "voxels per side (1 to 256)")("dim", po::value(&o.dim)->default_value(0),
                                          "expected dimension, 2 or 3 (0: take the library's)")(
            "assign", po::value(&o.assign)->default_value(o.assign),
            "homogeneous | layers (lower half of the layers along the last axis, then the upper) "
            "| a map: one library index per voxel, comma-separated, voxel index sum c_a n^a")(
            "pick", po::value(&o.pick),
            "the library packings of homogeneous (one index, default 0) or layers (two, default "
            "0,1)")("free-exterior", po::value(&o.free_exterior)->default_value(0),
                    "exterior vertices freed at random (the paper: 6)")(
            "seed", po::value(&o.seed)->default_value(0), "seed of the freed exterior vertices")(
            "flex-plane", po::value(&o.plane_name)->default_value(o.plane_name),
            "3D: the faces whose diagonals carry no spring: xy | xz | yz");
        add_moduli_options(opts, names, o.m, "C by linear | finite (the paper's strains)",
                           "stress | energy", false);
        opts.add_options()("out", po::value(&o.out),
                           "HDF5 file for the tessellation (group 'tessellation')");
        add_minimizer_options(opts, o.relax, "relaxation: ", true);
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm,
                           "granvox tessellate --library FILE.h5 [--library ...] --n n "
                           "[--assign homogeneous|layers|MAP] [--pick I[,J]] [--free-exterior k "
                           "--seed s] [--out FILE.h5] [--json]"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        if (o.n < 1 || o.n > 256)
            throw usage_error("--n must lie in 1 .. 256, got " + std::to_string(o.n));
        if (o.free_exterior < 0)
            throw usage_error("--free-exterior must be >= 0");
        finish_moduli_options(names, o.m);
        finish_minimizer_options(o.relax);
        o.m.finite.relax = o.relax.choice;
        parse_option(voxel_plane_names, "--flex-plane", o.plane_name);
        const int dim = library_dimension(o.library.front(), o.dim);
        return dim == 2 ? tessellate_run<2>(o) : tessellate_run<3>(o);
    });
}

int run_design(std::span<char*> args) {
    return guarded("design", [&] {
        design_options o;
        o.relax.name = "newton";
        std::string conv;
        auto& p = o.prm;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "library", po::value(&o.library)->required()->composing(),
            "voxel packings written by granvox jam or sweep (--boundary fix); repeat for more "
            "files; packings are numbered from 0 across them in order")(
            "n", po::value(&p.n)->default_value(p.n),
            "voxels per side (1 to 8)")("dim", po::value(&o.dim)->default_value(0),
                                        "expected dimension, 2 or 3 (0: take the library's)")(
            "objective", po::value(&o.objective)->default_value(o.objective),
            "A_G | A_C (the largest) | target (the closest to --target)")(
            "target", po::value(&o.target),
            "target C_mn, Voigt indices from 1: C11=0.5,C44=0.1 (relative distance)")(
            "population", po::value(&p.surrogate.population)->default_value(p.surrogate.population),
            "surrogate search: genomes per generation")(
            "generations",
            po::value(&p.surrogate.generations)->default_value(p.surrogate.generations),
            "surrogate search: generations")(
            "refine-population",
            po::value(&p.refine.population)->default_value(p.refine.population),
            "refinement on full simulations: genomes per generation")(
            "refine-generations",
            po::value(&p.refine.generations)->default_value(p.refine.generations),
            "refinement: generations")(
            "candidates", po::value(&p.candidates)->default_value(p.candidates),
            "surrogate designs and homogeneous tessellations simulated to start the refinement")(
            "sample", po::value(&p.sample)->default_value(p.sample),
            "random assignments simulated to measure the surrogate")(
            "seed", po::value(&p.seed)->default_value(p.seed),
            "seed of the searches and the sample")(
            "free-exterior", po::value(&p.sim.free_exterior)->default_value(0),
            "exterior vertices freed at random in every tessellation (the paper: 6)")(
            "free-seed", po::value(&p.sim.seed)->default_value(0),
            "seed of the freed exterior vertices (the same for every tessellation)")(
            "flex-plane", po::value(&o.plane_name)->default_value(o.plane_name),
            "3D: the faces whose diagonals carry no spring: xy | xz | yz")(
            "convention", po::value(&conv)->default_value("paper"),
            "anisotropy convention: paper | engineering")(
            "positive-definite", "only tessellations whose C is positive definite score (most "
                                 "voxels in held walls are not)")(
            "top", po::value(&o.top)->default_value(o.top), "simulated designs listed, best first")(
            "progress", po::value(&o.progress)->default_value(o.progress),
            "progress line on stderr: auto (on a terminal) | always | never")(
            "out", po::value(&o.out), "HDF5 file for the best design (group 'tessellation')");
        add_minimizer_options(opts, o.relax, "relaxation: ", true);
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm,
                           "granvox design --library FILE.h5 [--library ...] [--n n] "
                           "[--objective A_G|A_C|target] [--target C11=v,...] [--free-exterior k] "
                           "[--seed s] [--out FILE.h5] [--json]"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        p.goal.positive_definite = vm.count("positive-definite") > 0;
        if (p.n < 1 || p.n > 8)
            throw usage_error("--n must lie in 1 .. 8, got " + std::to_string(p.n));
        if (p.surrogate.population <= p.surrogate.elite || p.refine.population <= p.refine.elite)
            throw usage_error("--population and --refine-population must be >= " +
                              std::to_string(p.refine.elite + 1) + " (the " +
                              std::to_string(p.refine.elite) +
                              " fittest carried over, and at least one child)");
        if (p.surrogate.generations < 0 || p.refine.generations < 0)
            throw usage_error("--generations and --refine-generations must be >= 0");
        if (p.candidates < 1 || p.sample < 0 || o.top < 0 || p.sim.free_exterior < 0)
            throw usage_error("--candidates must be >= 1; --sample, --top, --free-exterior >= 0");
        if (o.progress != "auto" && o.progress != "always" && o.progress != "never")
            throw usage_error("--progress must be auto | always | never, got '" + o.progress + "'");
        p.goal.conv = parse_option(convention_names, "--convention", conv);
        finish_minimizer_options(o.relax);
        p.sim.relax = o.relax.choice;
        const int dim = library_dimension(o.library.front(), o.dim);
        return dim == 2 ? design_run<2>(o) : design_run<3>(o);
    });
}

} // namespace granvox::cli
