/// @file cmd_tessellation.cpp  The tessellation commands. `granvox tessellation --describe`: the
/// shared mesh of an n^D tessellation of voxels (boundary/wall_mesh.hpp) counted: vertices
/// (interior and exterior), faces, facets, edges (and those left without a spring by the FLEX
/// construction), hinges, and the facets shared by two voxels. `granvox tessellate`: a
/// tessellation assembled from a library of voxel packings (packing/tessellate.hpp), relaxed,
/// its C measured and compared with the mean of its voxels', unjamming flagged; stored in HDF5.
/// `granvox design`: the search of a library's assignments for the largest A_G or A_C or a target
/// C (packing/design.hpp), with a progress line on a terminal; the best design stored in HDF5.
/// Both workflows are library code (workflow/tessellate.hpp, workflow/design.hpp) that the
/// Python module calls too; here are their options and their printing.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>
#include <vector>

#include "boundary_common.hpp"
#include "granvox/boundary/wall_mesh.hpp"
#include "granvox/workflow/design.hpp"
#include "granvox/workflow/tessellate.hpp"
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
    // One table for the text and the JSON: the names of the record's mesh group (FORMAT.md).
    std::vector<field> table;
    field_writer w(table);
    w.count("dimension", D);
    w.count("n", o.n);
    w.vector("angles", Eigen::Map<const Eigen::VectorXd>(o.b.angle_values.data(),
                                                         Eigen::Index(o.b.angle_values.size())));
    w.text("flex_plane", D == 3 ? o.b.plane_name : std::string(""));
    w.count("voxels", long(m.cells.size()));
    w.count("vertices", m.vertices());
    w.count("interior_vertices", interior);
    w.count("exterior_vertices", m.vertices() - interior);
    w.count("faces", m.faces());
    w.text("facet_kind", D == 3 ? "triangle" : "segment");
    w.count("facets", long(m.facets.size()));
    w.count("shared_facets", shared);
    w.count("edges", long(m.edges.size()));
    w.count("springs", long(m.edges.size()) - springless);
    w.count("edges_without_spring", springless);
    w.text("edges_without_spring_are", D == 3 ? "the diagonals of the faces normal to the FLEX "
                                                "plane's normal"
                                              : "none (2D)");
    w.count("hinges", long(m.hinges.size()));
    w.text("hinges_are", D == 3 ? "one per face, about its diagonal" : "the corners of each voxel");
    w.number("eps_v", shape.volume);
    w.number("eps_a", shape.area);
    w.number("eps_l", shape.length);
    w.number("eps_theta", shape.bending);
    w.text("bending_form", bending_form<D>());
    w.number("volume", volume);
    if (o.json) {
        nlohmann::json j = io::to_json(table);
        j["command"] = "tessellation";
        print_json(j);
    } else {
        std::printf("# granvox tessellation: the FLEX mesh of %d^%d voxels%s\n", o.n, D,
                    D == 2 ? " (eps_theta = 0: 2D hinges carry no energy)" : "");
        print_fields(table);
    }
    return exit_ok;
}

struct tessellate_options : workflow::tessellate_setup {
    std::string out;
    bool json = false;
};

template <int D>
int tessellate_run(const tessellate_options& o) {
    const auto r = workflow::tessellate_library<D>(o);
    if (!o.out.empty())
        workflow::write_tessellation(o.out, "tessellate", r.sim, r.shape, o.plane_name, o.seed,
                                     r.table);
    if (o.json) {
        print_json(workflow::tessellate_report(r, o.out));
    } else {
        std::printf("# granvox tessellate: %d^%d voxels from %zu library packings, %d free "
                    "vertices (held: %s; %d interior, %d exterior freed with seed %llu)\n",
                    o.n, D, r.library, r.sim.scene.free_vertices(), o.hold.c_str(), r.interior,
                    o.free_exterior, static_cast<unsigned long long>(o.seed));
        print_fields(r.table);
        std::printf("# the tessellation's moduli\n");
        print_moduli(r.sim.m);
        if (!o.out.empty())
            std::printf("stored: %s:/tessellation\n", o.out.c_str());
    }
    return exit_ok;
}

struct design_options : workflow::design_setup {
    std::string out, progress = "auto";
    bool json = false;
};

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
        // The surrogate stage ranks by the surrogate's score, the others by simulations.
        char text[192];
        if (std::isnan(p.best))
            std::snprintf(text, sizeof text, "granvox design: %-11s %5ld/%-5ld", stage_.c_str(),
                          p.step, p.steps);
        else
            std::snprintf(text, sizeof text,
                          "granvox design: %-11s %5ld/%-5ld best %s %-12.6g %8ld evaluated",
                          stage_.c_str(), p.step, p.steps,
                          p.stage == "surrogate" ? "surrogate" : "simulated", p.best,
                          p.evaluations);
        line_.show(text);
    }
    void finish() { line_.finish(); }

  private:
    status_line line_;
    std::string stage_;
};

template <int D>
int design_run(const design_options& o) {
    const bool show = o.progress == "always" || (o.progress == "auto" && isatty(fileno(stderr)));
    progress_line line(show);
    const auto r = workflow::design_library<D>(o, [&](const design_progress& p) { line(p); });
    line.finish();
    if (!o.out.empty())
        workflow::write_design(o.out, r, o);
    if (o.json) {
        print_json(workflow::design_json(r.table, o.out));
    } else {
        std::printf("# granvox design: %d^%d voxels from %d library packings (%zu usable), "
                    "objective %s\n",
                    o.prm.n, D, r.search.library, r.search.usable.size(), o.objective.c_str());
        print_fields(r.table);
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
        if (!parse_options(args, opts, pos, vm, "tessellation"))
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

int run_tessellate(std::span<char*> args) {
    return guarded("tessellate", [&] {
        tessellate_options o;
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
            "seed", seed_option(o.seed), "seed of the freed exterior vertices (>= 0)")(
            "hold", po::value(&o.hold)->default_value(o.hold),
            "vertices held: exterior (the paper's; the interior relaxes with the grains) | all "
            "(every voxel keeps its walls: C^S is the mean of the voxels')")(
            "flex-plane", po::value(&o.plane_name)->default_value(o.plane_name),
            "3D: the faces whose diagonals carry no spring: xy | xz | yz");
        add_moduli_options(opts, names, o.m, "C by linear | finite (the paper's strains)",
                           "stress | energy", false);
        opts.add_options()("out", po::value(&o.out),
                           "HDF5 file for the tessellation (group 'tessellation')")(
            "force", "overwrite an existing output file");
        add_minimizer_options(opts, o.relax, "relaxation: ", true);
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "tessellate"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        finish_moduli_options(names, o.m);
        workflow::check_tessellate_setup(o);
        if (!o.out.empty())
            io::check_new_output(o.out, vm.count("force") > 0, o.library);
        const int dim = workflow::library_dimension(o.library.front(), o.dim);
        return dim == 2 ? tessellate_run<2>(o) : tessellate_run<3>(o);
    });
}

int run_design(std::span<char*> args) {
    return guarded("design", [&] {
        design_options o;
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
            "seed", seed_option(p.seed), "seed of the searches and the sample (>= 0)")(
            "exhaustive", po::value(&p.exhaustive)->default_value(p.exhaustive),
            "simulate every assignment when there are at most this many (usable packings ^ "
            "voxels; 0: never): the true optimum")(
            "free-exterior", po::value(&p.sim.free_exterior)->default_value(0),
            "exterior vertices freed at random in every tessellation (the paper: 6)")(
            "free-seed", seed_option(p.sim.seed),
            "seed of the freed exterior vertices (the same for every tessellation, >= 0)")(
            "flex-plane", po::value(&o.plane_name)->default_value(o.plane_name),
            "3D: the faces whose diagonals carry no spring: xy | xz | yz")(
            "convention", po::value(&o.convention)->default_value(o.convention),
            "anisotropy convention: paper | engineering")(
            "positive-definite", "only tessellations whose C is positive definite score (most "
                                 "voxels in held walls are not)")(
            "top", po::value(&o.top)->default_value(o.top), "simulated designs listed, best first")(
            "progress", po::value(&o.progress)->default_value(o.progress),
            "progress line on stderr: auto (on a terminal) | always | never")(
            "out", po::value(&o.out), "HDF5 file for the best design (group 'tessellation')")(
            "force", "overwrite an existing output file");
        add_minimizer_options(opts, o.relax, "relaxation: ", true);
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "design"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        p.goal.positive_definite = vm.count("positive-definite") > 0;
        workflow::check_design_setup(o);
        if (o.progress != "auto" && o.progress != "always" && o.progress != "never")
            throw usage_error("--progress must be auto | always | never, got '" + o.progress + "'");
        if (!o.out.empty())
            io::check_new_output(o.out, vm.count("force") > 0, o.library);
        const int dim = workflow::library_dimension(o.library.front(), o.dim);
        return dim == 2 ? design_run<2>(o) : design_run<3>(o);
    });
}

} // namespace granvox::cli
