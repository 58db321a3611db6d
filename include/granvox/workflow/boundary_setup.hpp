/// @file boundary_setup.hpp  A packing's boundary as a user names it (boundary, shape, angles,
/// flex_plane, wall_form: the options of `granvox jam` and `granvox sweep` and the keyword
/// arguments of `granvox.jam`), checked once for every route, the voxel it gives and the
/// boundary fields of the record it is stored with.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "granvox/core/parameter_error.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/io/scene_record.hpp"
#include "granvox/model/registry.hpp"
#include "granvox/scene/periodic_scene.hpp"
#include "granvox/scene/walled_scene.hpp"

namespace granvox::workflow {

/// The boundary parameters by name, and (finish_boundary_options) their parsed values.
struct boundary_options {
    std::string kind_name = "pbc", shape_name = "cubic", angles, plane_name = "xy",
                form_name = "per_triangle";
    voxel_plane plane = voxel_plane::xy;
    wall_form form = wall_form::per_triangle;
    std::vector<double> angle_values; ///< from --angles, else from --shape
};

/// Parses the boundary options for dimension dim; parameter_error on bad values (angles that
/// give no cell included).
inline void finish_boundary_options(boundary_options& b, int dim) {
    model::packing_boundary_names.parse_option("boundary", b.kind_name);
    b.plane = voxel_plane_names.parse_option("flex_plane", b.plane_name);
    b.form = wall_form_names.parse_option("wall_form", b.form_name);
    const voxel_shape shape = voxel_shape_names.parse_option("shape", b.shape_name);
    const std::size_t count = dim == 2 ? 1 : 3;
    b.angle_values.clear();
    if (!b.angles.empty()) {
        b.angle_values = number_list("angles", b.angles);
        if (b.angle_values.size() != count)
            throw parameter_error("{angles} needs " + std::to_string(count) + " value" +
                                  (count == 1 ? "" : "s") + " in " + std::to_string(dim) +
                                  "D, got " + std::to_string(b.angle_values.size()));
    } else {
        try {
            if (dim == 2) {
                const auto a = voxel_angles<2>(shape);
                b.angle_values.assign(a.begin(), a.end());
            } else {
                const auto a = voxel_angles<3>(shape);
                b.angle_values.assign(a.begin(), a.end());
            }
        } catch (const parameter_error& e) { // voxel_angles names the parameter it wants
            throw parameter_error("{shape}: " + e.text());
        }
    }
    try {
        if (dim == 2)
            voxel_cell<2, double>({b.angle_values[0]});
        else
            voxel_cell<3, double>({b.angle_values[0], b.angle_values[1], b.angle_values[2]});
    } catch (const std::invalid_argument& e) {
        throw parameter_error(std::string("{angles}: ") + e.what());
    }
    if (!model::boundary_walled(b.kind_name) && (!b.angles.empty() || b.shape_name != "cubic"))
        throw parameter_error("{shape} and {angles} describe voxels ({boundary} fix or flex)");
}

/// The unit-edge voxel matrix of the options.
template <int D>
mat<D, double> voxel_shape_matrix(const boundary_options& b) {
    std::array<double, D == 2 ? 1 : 3> a{};
    for (std::size_t k = 0; k < a.size(); ++k)
        a[k] = b.angle_values[k];
    return voxel_cell<D, double>(a);
}

/// The voxel a walled jamming with options b starts in.
template <int D>
model::voxel_spec<D> voxel_spec_of(const boundary_options& b) {
    return {voxel_shape_matrix<D>(b), b.form, b.plane};
}

/// The boundary fields of a packing record of scene s in state x made with options b
/// (io::set_state_fields, and for walls the FLEX plane and the shape name).
template <class Scene>
void set_boundary_fields(io::packing_record<Scene::dim, double>& rec, const Scene& s,
                         const Eigen::VectorXd& x, const boundary_options& b) {
    io::set_state_fields(rec, s, x);
    if constexpr (Scene::has_vertices) {
        rec.flex_plane = Scene::boundary_type::flexible ? b.plane_name : "";
        rec.shape = b.angles.empty() ? b.shape_name : "angles";
    }
}

} // namespace granvox::workflow
