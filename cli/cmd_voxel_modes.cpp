/// @file cmd_voxel_modes.cpp  `granvox voxel-modes`: the options, then the library's workflow
/// (workflow/voxel_modes.hpp: the empty flexible voxel's dynamical matrix, its zero modes, the
/// shear mode) printed as text or as its JSON report.
#include <cstdio>
#include <string>

#include "boundary_common.hpp"
#include "granvox/workflow/voxel_modes.hpp"

namespace granvox::cli {

namespace {

struct modes_options {
    int dim = 3;
    bool json = false;
    boundary_options b;
};

template <int D>
int modes_run(const modes_options& o) {
    const auto r = workflow::voxel_modes<D>(voxel_shape_matrix<D>(o.b), o.b.plane);
    if (o.json) {
        print_json(workflow::voxel_modes_report<D>(r, o.b.plane_name, o.b.angle_values));
    } else {
        std::printf("# granvox voxel-modes: empty FLEX voxel, %dD, %d coordinates, springs off "
                    "the diagonals of the %s faces\n",
                    D, r.dof, D == 3 ? o.b.plane_name.c_str() : "(none: 2D)");
        std::printf("eigenvalues:");
        for (int k = 0; k < r.dof; ++k)
            std::printf(" %.6g", r.eigenvalues[k]);
        std::printf("\nzero modes: %d (rigid body %d, deformation %d; expected %d + 1)\n",
                    r.zero_modes, r.rigid_modes, r.shear_modes, D * (D + 1) / 2);
        std::printf("overlap of the deformation mode with the %s simple shear: %.12f\n",
                    D == 3 ? o.b.plane_name.c_str() : "xy", r.shear_overlap);
    }
    return exit_ok;
}

} // namespace

int run_voxel_modes(std::span<char*> args) {
    return guarded("voxel-modes", [&] {
        modes_options o;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "dim", po::value(&o.dim)->default_value(3),
            "dimension, 2 or 3")("plane", po::value(&o.b.plane_name)->default_value("xy"),
                                 "3D: the faces whose diagonals carry no spring: xy | xz | yz")(
            "shape", po::value(&o.b.shape_name)->default_value("cubic"),
            "cubic | rhombohedral | triclinic (3D)")("angles", po::value(&o.b.angles),
                                                     "voxel angles in degrees instead of --shape");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "voxel-modes"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        if (o.dim != 2 && o.dim != 3)
            throw usage_error("--dim must be 2 or 3, got " + std::to_string(o.dim));
        o.b.kind_name = "flex";
        finish_boundary_options(o.b, o.dim);
        return o.dim == 2 ? modes_run<2>(o) : modes_run<3>(o);
    });
}

} // namespace granvox::cli
