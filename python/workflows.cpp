/// @file workflows.cpp  The library's workflows (include/granvox/workflow/) in Python: each the
/// function the CLI command of the same name calls, returning its JSON report as a dict.
#include <limits>
#include <optional>
#include <string>

#include "module.hpp"

#include "../cli/boundary_common.hpp"
#include "../cli/packing_common.hpp"
#include "../cli/packing_scene.hpp"
#include "granvox/workflow/rearrangements.hpp"
#include "granvox/workflow/voxel_modes.hpp"

namespace granvox::python {

namespace {

/// `granvox voxel-modes --json`: the options checked by the CLI's own function.
py::object voxel_modes_py(int dim, const std::string& plane, const std::string& shape,
                          const std::string& angles) {
    if (dim != 2 && dim != 3)
        throw cli::usage_error("--dim must be 2 or 3, got " + std::to_string(dim));
    cli::boundary_options b;
    b.kind_name = "flex";
    b.plane_name = plane;
    b.shape_name = shape;
    b.angles = angles;
    cli::finish_boundary_options(b, dim);
    const nlohmann::json j = released([&] {
        if (dim == 2)
            return workflow::voxel_modes_report<2>(
                workflow::voxel_modes<2>(cli::voxel_shape_matrix<2>(b), b.plane), b.plane_name,
                b.angle_values);
        return workflow::voxel_modes_report<3>(
            workflow::voxel_modes<3>(cli::voxel_shape_matrix<3>(b), b.plane), b.plane_name,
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
        throw std::invalid_argument("--increments is out of range");
    setup.prm.increments = int(increments);
    setup.prm.dp_min = dp_min;
    setup.prm.dp_max = dp_max;
    setup.prm.gamma_start = gamma_start;
    setup.prm.gamma_max = gamma_max;
    setup.prm.precision = precision;
    cli::minimizer_options relax;
    relax.name = minimizer;
    relax.choice.force_tol = tol;
    relax.choice.dt0 = dt;
    cli::finish_minimizer_options(relax);
    setup.prm.relax = relax.choice;
    workflow::check_rearrangement_setup(setup);
    cli::check_stored_packing_options(dim);
    const auto r =
        released([&] { return workflow::rearrangements_of_stored(path, group, dim, setup); });
    py::dict d = to_python(r.report.table);
    d["command"] = "rearrangements";
    d["in"] = path;
    d["path"] = r.group;
    return d;
}

} // namespace

void bind_workflows(py::module_& m) {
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
}

} // namespace granvox::python
