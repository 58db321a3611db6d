/// @file workflows.cpp  The library's workflows (include/granvox/workflow/) in Python: each the
/// function the CLI command of the same name calls, returning its JSON report as a dict.
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "module.hpp"

#include "granvox/io/crystal_db.hpp"
#include "granvox/workflow/boundary_setup.hpp"
#include "granvox/workflow/convert.hpp"
#include "granvox/workflow/crystal_networks.hpp"
#include "granvox/workflow/design.hpp"
#include "granvox/workflow/ensemble.hpp"
#include "granvox/workflow/minimizer_setup.hpp"
#include "granvox/workflow/rearrangements.hpp"
#include "granvox/workflow/tessellate.hpp"
#include "granvox/workflow/voxel_modes.hpp"

namespace granvox::python {

namespace {

/// `granvox voxel-modes --json`: the options checked by the CLI's own function.
py::object voxel_modes_py(int dim, const std::string& plane, const std::string& shape,
                          const std::string& angles) {
    if (dim != 2 && dim != 3)
        throw parameter_error("{dim} must be 2 or 3, got " + std::to_string(dim));
    workflow::boundary_options b;
    b.kind_name = "flex";
    b.plane_name = plane;
    b.shape_name = shape;
    b.angles = angles;
    workflow::finish_boundary_options(b, dim);
    const nlohmann::json j = released([&] {
        if (dim == 2)
            return workflow::voxel_modes_report<2>(
                workflow::voxel_modes<2>(workflow::voxel_shape_matrix<2>(b), b.plane), b.plane_name,
                b.angle_values);
        return workflow::voxel_modes_report<3>(
            workflow::voxel_modes<3>(workflow::voxel_shape_matrix<3>(b), b.plane), b.plane_name,
            b.angle_values);
    });
    return to_python(j);
}

/// `granvox rearrangements --json` on a stored packing: the options checked by the library's
/// check_rearrangement_setup (the CLI's), before the file is read.
py::dict rearrangements_py(const std::string& path, const std::string& group, int dim,
                           const std::string& test, double threshold, long increments,
                           double dp_min, double dp_max, const std::string& shear,
                           double gamma_start, double gamma_max, double precision,
                           const std::optional<std::string>& hold, const std::string& minimizer,
                           double tol, double dt) {
    workflow::rearrangement_setup setup;
    setup.test = test;
    setup.shear = shear;
    setup.hold = hold.value_or("volume");
    setup.hold_given = hold.has_value();
    setup.prm.threshold = threshold;
    if (increments > std::numeric_limits<int>::max() ||
        increments < std::numeric_limits<int>::min())
        throw parameter_error("{increments} is out of range");
    setup.prm.increments = int(increments);
    setup.prm.dp_min = dp_min;
    setup.prm.dp_max = dp_max;
    setup.prm.gamma_start = gamma_start;
    setup.prm.gamma_max = gamma_max;
    setup.prm.precision = precision;
    setup.prm.relax =
        minimizer_of(minimizer, tol, dt, minimize::choice<double>{}.max_iterations).choice;
    const auto r = // checks the setup and dim before it reads the file
        released([&] { return workflow::rearrangements_of_stored(path, group, dim, setup); });
    py::dict d = to_python(r.report.table);
    d["command"] = "rearrangements";
    d["in"] = path;
    d["path"] = r.group;
    return d;
}

/// A list of library indices as the CLI takes it: "0,1" (a str passes as it is).
std::string index_text(const std::variant<std::string, std::vector<long>>& v) {
    if (const auto* text = std::get_if<std::string>(&v))
        return *text;
    std::string out;
    for (const long k : std::get<std::vector<long>>(v))
        out += (out.empty() ? "" : ",") + std::to_string(k);
    return out.empty() ? "," : out; // an empty list: refused as the empty map it is
}

/// The library files: one path or a list of them.
std::vector<std::string>
library_files(const std::variant<std::string, std::vector<std::string>>& v) {
    if (const auto* one = std::get_if<std::string>(&v))
        return {*one};
    return std::get<std::vector<std::string>>(v);
}

/// `granvox tessellate --json`: the setup checked by the library's check_tessellate_setup.
py::dict tessellate_py(const std::variant<std::string, std::vector<std::string>>& library, int n,
                       int dim, const std::variant<std::string, std::vector<long>>& assign,
                       const std::optional<std::variant<std::string, std::vector<long>>>& pick,
                       int free_exterior, std::uint64_t seed, const std::string& flex_plane,
                       const std::string& method, const std::string& definition, double step,
                       const std::string& scheme, const std::string& convention,
                       const std::string& minimizer, double tol, double dt, long max_iterations,
                       const std::string& out, const std::string& hold, bool force) {
    workflow::tessellate_setup o;
    o.library = library_files(library);
    o.n = n;
    o.dim = dim;
    o.assign = index_text(assign);
    o.pick = pick ? index_text(*pick) : std::string();
    o.hold = hold;
    o.free_exterior = free_exterior;
    o.seed = seed;
    o.plane_name = flex_plane;
    workflow::moduli_names names;
    names.method = method;
    names.definition = definition;
    names.scheme = scheme;
    names.convention = convention;
    o.m.finite.gamma = step;
    workflow::finish_moduli_options(names, o.m);
    o.relax = minimizer_fields(minimizer, tol, dt, max_iterations);
    workflow::check_tessellate_setup(o);
    if (!out.empty())
        io::check_new_output(out, force, o.library);
    // The report of tessellate_report, with its matrices as arrays: the field tables.
    const auto [table, moduli] = released([&] {
        const int d = workflow::library_dimension(o.library.front(), o.dim);
        auto run = [&]<int D>() {
            const auto r = workflow::tessellate_library<D>(o);
            if (!out.empty())
                workflow::write_tessellation(out, "tessellate", r.sim, r.shape, o.plane_name,
                                             o.seed, r.table, io::writer::this_one);
            return std::pair(r.table, elastic::fields(r.sim.m));
        };
        return d == 2 ? run.template operator()<2>() : run.template operator()<3>();
    });
    py::dict dict = to_python(table);
    dict["command"] = "tessellate";
    dict["moduli"] = to_python(moduli);
    dict["out"] = out.empty() ? py::object(py::none()) : py::object(py::str(out));
    return dict;
}

/// `granvox design --json`: the setup checked by the library's check_design_setup.
py::dict design_py(const std::variant<std::string, std::vector<std::string>>& library, int n,
                   int dim, const std::string& objective, const std::string& target, int population,
                   int generations, int refine_population, int refine_generations, int candidates,
                   int sample, std::uint64_t seed, int free_exterior, std::uint64_t free_seed,
                   const std::string& flex_plane, const std::string& convention,
                   bool positive_definite, int top, const std::string& minimizer, double tol,
                   double dt, long max_iterations, const std::string& out, bool force,
                   long exhaustive) {
    workflow::design_setup o;
    o.library = library_files(library);
    o.dim = dim;
    o.top = top;
    o.objective = objective;
    o.target = target;
    o.plane_name = flex_plane;
    o.convention = convention;
    auto& p = o.prm;
    p.n = n;
    p.surrogate.population = population;
    p.surrogate.generations = generations;
    p.refine.population = refine_population;
    p.refine.generations = refine_generations;
    p.candidates = candidates;
    p.sample = sample;
    p.exhaustive = exhaustive;
    p.seed = seed;
    p.sim.free_exterior = free_exterior;
    p.sim.seed = free_seed;
    p.goal.positive_definite = positive_definite;
    o.relax = minimizer_fields(minimizer, tol, dt, max_iterations);
    workflow::check_design_setup(o);
    if (!out.empty())
        io::check_new_output(out, force, o.library);
    // The report of design_json, with its matrices as arrays: the field table.
    const std::vector<field> table = released([&] {
        const int d = workflow::library_dimension(o.library.front(), o.dim);
        auto run = [&]<int D>() {
            const auto r = workflow::design_library<D>(o);
            if (!out.empty())
                workflow::write_design(out, r, o, io::writer::this_one);
            return r.table;
        };
        return d == 2 ? run.template operator()<2>() : run.template operator()<3>();
    });
    py::dict dict = to_python(table);
    dict["command"] = "design";
    dict["out"] = out.empty() ? py::object(py::none()) : py::object(py::str(out));
    return dict;
}

/// `granvox run --json`: config None (the embedded default), a dict (the configuration itself) or
/// a str (the path of a JSON file, as the CLI's CONFIG).
py::dict run_py(const py::object& config, const std::optional<std::string>& out, bool resume,
                int threads, const std::optional<long>& max_members, bool force) {
    std::string text = workflow::default_config, source = "the default configuration";
    if (py::isinstance<py::dict>(config)) {
        text = py::cast<std::string>(py::module_::import("json").attr("dumps")(config));
        source = "the configuration";
    } else if (py::isinstance<py::str>(config)) {
        source = py::cast<std::string>(config);
        text = io::detail::read_binary_file(source);
    } else if (!config.is_none()) {
        throw parameter_error("{config} must be None, a dict or the path of a JSON file");
    }
    const workflow::run_config c = workflow::parse_config(text, source);
    workflow::ensemble_options o;
    o.out = out.value_or(c.out);
    o.resume = resume;
    o.force = force;
    o.threads = threads;
    if (max_members && *max_members < 0)
        throw parameter_error("{max_members} must be >= 0");
    o.max_members = max_members.value_or(-1);
    workflow::check_ensemble_options(o);
    const nlohmann::json j = released([&] {
        return workflow::with_dimension_and_potential(
            c.setup, [&]<int D, class P>() { return workflow::run_ensemble<D, P>(c, o); });
    });
    return to_python(j);
}

py::dict convert_py(const std::string& path, const std::string& out, const std::string& in_format,
                    const std::string& out_format, const std::string& group, long frame, int dim,
                    const std::string& potential, int table_points, bool force) {
    workflow::convert_options o;
    o.in = path;
    o.out = out;
    o.in_format = in_format;
    o.out_format = out_format;
    o.source = {group, frame, dim, potential};
    o.table_points = table_points;
    o.force = force;
    // this process writes (no fork under an interpreter): the HDF5 file built in memory
    return to_python(released([&] { return workflow::convert(o, io::writer::this_one); }));
}

/// `granvox crystal-networks --json`: the settings checked by the library (crystal_network_params).
py::object crystal_networks_py(const std::string& structures, const std::optional<std::string>& dft,
                               const std::string& bonds, const std::string& stiffness, int copies,
                               const std::vector<double>& pressures,
                               const std::vector<std::string>& only, long limit,
                               const std::string& convention, const std::string& minimizer,
                               double tol, double dt, long max_iterations) {
    workflow::crystal_networks_setup setup;
    setup.structures = structures;
    setup.dft = dft.value_or("");
    setup.only = only;
    setup.limit = limit;
    setup.prm.bonds = workflow::bond_rule_names.parse_option("bonds", bonds);
    setup.prm.stiffness = workflow::spring_rule_names.parse_option("stiffness", stiffness);
    setup.prm.copies = copies;
    setup.prm.pressures = pressures;
    setup.prm.conv = convention_names.parse_option("convention", convention);
    workflow::minimizer_options relax;
    relax.name = minimizer;
    relax.choice.force_tol = tol;
    relax.choice.dt0 = dt;
    relax.choice.max_iterations = max_iterations;
    workflow::finish_minimizer_options(relax);
    setup.prm.relax = relax.choice;
    return to_python(released([&] { return workflow::crystal_networks_report(setup); }));
}

} // namespace

void bind_workflows(py::module_& m) {
    const workflow::crystal_network_params cn;
    m.def("crystal_networks", &crystal_networks_py, py::arg("structures"),
          py::arg("dft") = py::none(), py::arg("bonds") = "union",
          py::arg("stiffness") = "potential", py::arg("copies") = cn.copies,
          py::arg("pressures") = cn.pressures, py::arg("only") = std::vector<std::string>{},
          py::arg("limit") = -1, py::arg("convention") = "paper", py::arg("minimizer") = "fire2",
          py::arg("tol") = cn.relax.force_tol, py::arg("dt") = cn.relax.dt0,
          py::arg("max_iterations") = cn.relax.max_iterations,
          R"doc(The spring networks of the cubic crystals (paper Appendix D):
`granvox crystal-networks --json` (docs/ELASTIC.md, "Crystal spring networks").

structures: data/crystal_networks_2015.json.gz of the repository (docs/FORMAT.md, "Crystal
structures"); dft: data/crystals_2015.json.gz to compare crystal by crystal, or None. bonds:
"union" or "intersection" of CrystalNN's per-site lists; stiffness: "potential" (k = eps/r0^2) or
"equal"; copies: the supercell is copies^3 unit cells; pressures: targets in eps/<r0>^3 (0: as
built); only: material ids; limit: at most this many crystals (-1: all). Returns the report: the
settings, "networks" (one dict per crystal: counts, verdict, per pressure A_G, A_C, A^U relaxed
and affine, pivots, C) and "summary".)doc");
    const workflow::convert_options c;
    m.def("convert", &convert_py, py::arg("path"), py::arg("out"), py::arg("in_format") = "",
          py::arg("out_format") = "", py::arg("group") = "", py::arg("frame") = c.source.frame,
          py::arg("dim") = c.source.dim, py::arg("potential") = "",
          py::arg("table_points") = c.table_points, py::arg("force") = c.force,
          R"doc(A packing from one file format to another: `granvox convert --json`
(docs/FORMAT.md, "Other codes' formats").

path, out: the file read and the file written (the CLI's --in, --out); in_format, out_format:
their formats, "hdf5", "extxyz", "lammps-data", "lammps-dump" or "gsd" ("": by extension, .h5
.xyz .data .dump .gsd). group: an HDF5 input's packing (default the file's, e.g. "sweep/03");
frame: a dump's, GSD or extended XYZ file's (-1 the last); dim: the dimension expected (0 the
file's); potential: the contact law of a file that names none ("": harmonic; one that
contradicts the file's is refused). A LAMMPS data file X.data gets the input script X.in and the
pair table X.table (table_points rows a pair of grain sizes) beside it: `lmp -in X.in`, run in
that directory, prints granvox's energy and pressure. force=True overwrites existing outputs.
Walls go to HDF5 and extended XYZ only. Returns the CLI's report as a dict (formats, dimension,
n_grains, rotated, written, keeps). Raises ValueError for a bad option, granvox.InputError for a
file it cannot read, granvox.OutputError for one it may not write.)doc");
    m.def("voxel_modes", &voxel_modes_py, py::arg("dim") = 3, py::arg("plane") = "xy",
          py::arg("shape") = "cubic", py::arg("angles") = "",
          R"doc(The zero modes of an empty flexible (FLEX) voxel: `granvox voxel-modes --json`.

The Hessian of the voxel's shape energy over its vertex coordinates (its dynamical matrix,
paper Eq. (4)) with the FLEX construction: edge springs except the diagonals of the faces normal
to `plane` (3D: "xy", "xz" or "yz"), bending hinges, no area or volume terms. shape: "cubic",
"rhombohedral" or "triclinic" (3D), or angles="A,B,C" in degrees (2D: "A").

Returns a dict: eigenvalues (ascending), zero_modes, rigid_modes (the rigid-body motions among
them: D (D + 1) / 2), shear_modes (the rest: the paper's one shear mode), shear_overlap (of that
mode with the simple shear of the plane, 1 when it is that shear), vertices and shear_mode
(lists of D-vectors), dof, dimension, plane, angles. The same numbers as the CLI, bit for bit.)doc");
    const workflow::rearrangement_setup d;
    m.def("rearrangements", &rearrangements_py, py::arg("path"), py::arg("group") = "",
          py::arg("dim") = 0, py::arg("test") = d.test, py::arg("threshold") = d.prm.threshold,
          py::arg("increments") = d.prm.increments, py::arg("dp_min") = d.prm.dp_min,
          py::arg("dp_max") = d.prm.dp_max, py::arg("shear") = d.shear,
          py::arg("gamma_start") = d.prm.gamma_start, py::arg("gamma_max") = d.prm.gamma_max,
          py::arg("precision") = d.prm.precision, py::arg("hold") = py::none(),
          py::arg("minimizer") = "newton", py::arg("tol") = 1e-14, py::arg("dt") = 0.05,
          R"doc(How far a stored packing can be compressed or sheared before its contact network
changes: `granvox rearrangements --json` (paper Fig. 3; docs/PHYSICS.md, section 4.5).

path, group, dim: the packing, as read_packing names it. test: "compress" (the pressure raised
by `increments` log-spaced steps dp from dp_min to dp_max; dp_b is the smallest that changes the
contacts) or "shear" (simple shear of component `shear`, doubled from gamma_start up to
gamma_max, then bisected to `precision`; hold "volume", the paper's, or "pressure"). A pair is a
contact when its overlap exceeds `threshold`. Every state is relaxed with `minimizer` (damped
Newton by default) to max force `tol`.

Returns the dict of the CLI's JSON: dp_b or dgamma_b (NaN when nothing changed), the contacts
broken and made there, relaxations, ok and diagnosis (a test that did not finish is ok=False;
the CLI then exits 1). Raises ValueError for bad options with the CLI's message, InputError for
a file that is not a relaxed packing (a spring network is refused).)doc");

    const workflow::tessellate_setup t;
    const minimize::choice<double> relax;
    m.def("tessellate", &tessellate_py, py::arg("library"), py::arg("n") = t.n,
          py::arg("dim") = t.dim, py::arg("assign") = t.assign, py::arg("pick") = py::none(),
          py::arg("free_exterior") = t.free_exterior, py::arg("seed") = t.seed,
          py::arg("flex_plane") = t.plane_name, py::arg("method") = "linear",
          py::arg("definition") = "stress", py::arg("step") = t.m.finite.gamma,
          py::arg("scheme") = "forward", py::arg("convention") = "paper",
          py::arg("minimizer") = t.relax.name, py::arg("tol") = relax.force_tol,
          py::arg("dt") = relax.dt0, py::arg("max_iterations") = relax.max_iterations,
          py::arg("out") = "", py::arg("hold") = t.hold, py::arg("force") = false,
          R"doc(A tessellation of voxel packings, relaxed and measured: `granvox tessellate --json`
(paper Sec. II C; docs/PHYSICS.md, section 2).

library: a file written by `granvox jam` or `granvox sweep` (or granvox.jam) with
boundary="fix" or "flex", or a list of them; their packings are numbered from 0 across the
files in order. n: voxels per side. assign: "homogeneous" (one packing everywhere, pick=[k]),
"layers" (the lower half of the layers along the last axis, then the upper: pick=[i, j]), or a
map, one library index per voxel (voxel index sum_a c_a n^a), as a list or "0,1,...".
hold="exterior" (the paper's): the interior vertices are freed, and free_exterior exterior ones
drawn with seed; hold="all": every vertex stays held (C^S is then the mean of the voxels'
C^S, C_reference, exactly). Every state is
relaxed with `minimizer` (damped Newton) to max force `tol`; C is measured by `method` as
granvox.moduli does. out="FILE.h5" stores the tessellation as group 'tessellation' (readable by
read_packing and moduli).

Returns the dict of the CLI's JSON: the tessellation's fields (grains, hold, free_vertex_count,
freed_exterior_vertices, relaxed,
unjammed and why, C_difference against C_reference, the mean C of its voxels alone, ...) and
"moduli" (the measurement's fields, C among them). The same numbers as the CLI, bit for bit
(the timings aside). Raises ValueError for bad parameters, InputError for a library file that
is not one.)doc");
    const workflow::design_setup g;
    m.def("design", &design_py, py::arg("library"), py::arg("n") = g.prm.n, py::arg("dim") = g.dim,
          py::arg("objective") = g.objective, py::arg("target") = "",
          py::arg("population") = g.prm.surrogate.population,
          py::arg("generations") = g.prm.surrogate.generations,
          py::arg("refine_population") = g.prm.refine.population,
          py::arg("refine_generations") = g.prm.refine.generations,
          py::arg("candidates") = g.prm.candidates, py::arg("sample") = g.prm.sample,
          py::arg("seed") = g.prm.seed, py::arg("free_exterior") = g.prm.sim.free_exterior,
          py::arg("free_seed") = g.prm.sim.seed, py::arg("flex_plane") = g.plane_name,
          py::arg("convention") = g.convention, py::arg("positive_definite") = false,
          py::arg("top") = g.top, py::arg("minimizer") = g.relax.name,
          py::arg("tol") = relax.force_tol, py::arg("dt") = relax.dt0,
          py::arg("max_iterations") = relax.max_iterations, py::arg("out") = "",
          py::arg("force") = false, py::arg("exhaustive") = g.prm.exhaustive,
          R"doc(The search of a voxel library's assignments for a designed tessellation:
`granvox design --json` (docs/PHYSICS.md, section 2, designed tessellations).

library: as for tessellate. objective: "A_G" or "A_C" (the largest) or "target" (the C closest
to target="C11=v,C44=w,...", Voigt indices from 1). Where there are at most `exhaustive`
assignments (usable packings ^ voxels), every one is simulated: the true optimum (search
"exhaustive"). Otherwise: a genetic search on the
surrogate (the mean C of the voxels; population, generations), a sample of random assignments
simulated to measure the surrogate, and a refinement on full simulations (refine_population,
refine_generations) from `candidates` designs; seed seeds all of it, free_exterior and free_seed
free exterior vertices in every tessellation. positive_definite: only tessellations whose C is
positive definite score. out="FILE.h5" stores the best design as group 'tessellation'.

Returns the dict of the CLI's JSON: the best design (best_assignment, best_score, best_C,
best_A_G, ...), the best homogeneous tessellation and the surrogate's best, the surrogate's
accuracy (sample_*, refined_*), the top designs, counts and timings. The same numbers as the
CLI, bit for bit (the timings aside).)doc");
    m.def("run", &run_py, py::arg("config") = py::none(), py::arg("out") = py::none(),
          py::arg("resume") = false, py::arg("threads") = 1, py::arg("max_members") = py::none(),
          py::arg("force") = false,
          R"doc(An ensemble run: `granvox run [CONFIG] --json` (docs/RUNS.md; the configuration's
fields in docs/FORMAT.md, "Run configuration").

config: None (the embedded default, `granvox run --print-default`), a dict (the configuration)
or the path of a JSON file. For each N and seed a member: a packing jammed at the lowest
pressure, carried through the log-spaced pressures, C and its anisotropy at each. out: the store
(default: the configuration's "out"). Members are written one file each into `<out>.parts/` as
they finish, and the store assembled when all are there; resume=True keeps the members already
written (a killed run resumed stores the same numbers, bit for bit); max_members computes at
most that many now. threads: members computed at once. force=True removes an existing store
and its parts and runs again.

Returns the dict of the CLI's summary: complete, members, computed, remaining (when
max_members stopped early), failed, threads, ranks (1), seconds. Ctrl-C stops the run: the
calling thread's member at once, the other threads' at their next evaluation; the members
written so far stay, for resume=True. The store equals the CLI's, bit for bit
(timings aside). Raises ValueError for a bad parameter (a store that exists without resume
among them), granvox.InputError for a bad configuration or a store of another one.)doc");
}

} // namespace granvox::python
