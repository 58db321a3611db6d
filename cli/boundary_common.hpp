/// @file boundary_common.hpp  The boundary options of `granvox jam` and `granvox sweep`
/// (--boundary, --shape, --angles, --flex-plane, --wall-form), and the scenes they make and read
/// back from a packing record.
#pragma once

#include <array>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/io/scene_record.hpp"
#include "granvox/scene/periodic_scene.hpp"
#include "granvox/scene/walled_scene.hpp"

namespace granvox::cli {

/// Boundary kinds of the CLI.
enum class boundary_kind { pbc, fix, flex };

inline constexpr enum_names<boundary_kind, 3> boundary_kind_names{
    "boundary",
    {{{boundary_kind::pbc, "pbc"}, {boundary_kind::fix, "fix"}, {boundary_kind::flex, "flex"}}}};

struct boundary_options {
    std::string kind_name = "pbc", shape_name = "cubic", angles, plane_name = "xy",
                form_name = "per_triangle";
    boundary_kind kind = boundary_kind::pbc;
    voxel_plane plane = voxel_plane::xy;
    wall_form form = wall_form::per_triangle;
    std::vector<double> angle_values; ///< from --angles, else from --shape
};

inline void add_boundary_options(po::options_description& opts, boundary_options& b) {
    opts.add_options()("boundary", po::value(&b.kind_name)->default_value(b.kind_name),
                       boundary_kind_names.choices().c_str())(
        "shape", po::value(&b.shape_name)->default_value(b.shape_name),
        "voxel shape (fix, flex): cubic | rhombohedral | triclinic (3D); 2D: cubic (a square)")(
        "angles", po::value(&b.angles),
        "voxel angles in degrees instead of --shape: theta_xy,theta_xz,theta_yz (3D), theta_xy "
        "(2D)")("flex-plane", po::value(&b.plane_name)->default_value(b.plane_name),
                "flex, 3D: the faces whose diagonals carry no spring: xy | xz | yz")(
        "wall-form", po::value(&b.form_name)->default_value(b.form_name),
        "grain-wall energy: per_triangle (the paper's) | per_face");
}

/// Parses the boundary options for dimension dim; usage_error on bad values (angles that give
/// no cell included).
inline void finish_boundary_options(boundary_options& b, int dim) {
    b.kind = parse_option(boundary_kind_names, "--boundary", b.kind_name);
    b.plane = parse_option(voxel_plane_names, "--flex-plane", b.plane_name);
    b.form = parse_option(wall_form_names, "--wall-form", b.form_name);
    const voxel_shape shape = parse_option(voxel_shape_names, "--shape", b.shape_name);
    const std::size_t count = dim == 2 ? 1 : 3;
    b.angle_values.clear();
    if (!b.angles.empty()) {
        std::stringstream in(b.angles);
        std::string item;
        while (std::getline(in, item, ',')) {
            std::size_t used = 0;
            double v = 0;
            try {
                v = std::stod(item, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != item.size())
                throw usage_error("--angles: '" + item + "' is not a number");
            b.angle_values.push_back(v);
        }
        if (b.angle_values.size() != count)
            throw usage_error("--angles needs " + std::to_string(count) + " value" +
                              (count == 1 ? "" : "s") + " in " + std::to_string(dim) + "D, got " +
                              std::to_string(b.angle_values.size()));
    } else {
        try {
            if (dim == 2) {
                const auto a = voxel_angles<2>(shape);
                b.angle_values.assign(a.begin(), a.end());
            } else {
                const auto a = voxel_angles<3>(shape);
                b.angle_values.assign(a.begin(), a.end());
            }
        } catch (const std::invalid_argument& e) {
            throw usage_error(std::string("--shape: ") + e.what());
        }
    }
    try {
        if (dim == 2)
            voxel_cell<2, double>({b.angle_values[0]});
        else
            voxel_cell<3, double>({b.angle_values[0], b.angle_values[1], b.angle_values[2]});
    } catch (const std::invalid_argument& e) {
        throw usage_error(std::string("--angles: ") + e.what());
    }
    if (b.kind == boundary_kind::pbc && (!b.angles.empty() || b.shape_name != "cubic"))
        throw usage_error("--shape and --angles describe voxels (--boundary fix or flex)");
}

/// The unit-edge voxel matrix of the options.
template <int D>
mat<D, double> voxel_shape_matrix(const boundary_options& b) {
    std::array<double, D == 2 ? 1 : 3> a{};
    for (std::size_t k = 0; k < a.size(); ++k)
        a[k] = b.angle_values[k];
    return voxel_cell<D, double>(a);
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

} // namespace granvox::cli
