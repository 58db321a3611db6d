/// @file boundary_common.hpp  The boundary options of `granvox jam`, `granvox sweep` and
/// `granvox voxel-modes` on the command line (workflow/boundary_setup.hpp checks them).
#pragma once

#include "command.hpp"
#include "granvox/workflow/boundary_setup.hpp"

namespace granvox::cli {

using workflow::boundary_options;
using workflow::finish_boundary_options;
using workflow::set_boundary_fields;
using workflow::voxel_shape_matrix;

inline void add_boundary_options(po::options_description& opts, boundary_options& b) {
    opts.add_options()("boundary", po::value(&b.kind_name)->default_value(b.kind_name),
                       model::packing_boundary_names.choices().c_str())(
        "shape", po::value(&b.shape_name)->default_value(b.shape_name),
        "voxel shape (fix, flex): cubic | rhombohedral | triclinic (3D); 2D: cubic (a square)")(
        "angles", po::value(&b.angles),
        "voxel angles in degrees instead of --shape: theta_xy,theta_xz,theta_yz (3D), theta_xy "
        "(2D)")("flex-plane", po::value(&b.plane_name)->default_value(b.plane_name),
                "flex, 3D: the faces whose diagonals carry no spring: xy | xz | yz")(
        "wall-form", po::value(&b.form_name)->default_value(b.form_name),
        "grain-wall energy: per_triangle (the paper's) | per_face");
}

} // namespace granvox::cli
