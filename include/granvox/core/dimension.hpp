/// @file dimension.hpp  The spatial dimension concept and the fixed-size Eigen types it carries.
#pragma once

#include <Eigen/Core>

namespace granvox {

/// Spatial dimensions granvox is generated for: disks in 2D, spheres in 3D.
template <int D>
concept spatial_dimension = (D == 2 || D == 3);

/// Scalar types granvox computes in (double, long double; float for experiments).
template <class T>
concept real_scalar = std::is_floating_point_v<T>;

/// A position or force vector in D dimensions.
template <int D, real_scalar T = double>
requires spatial_dimension<D>
using vec = Eigen::Matrix<T, D, 1>;

/// A D x D matrix (strain, stress, cell, rotation).
template <int D, real_scalar T = double>
requires spatial_dimension<D>
using mat = Eigen::Matrix<T, D, D>;

/// n^D: the voxels of an n^D tessellation.
template <int D>
constexpr int lattice_cells(int n) {
    int c = 1;
    for (int a = 0; a < D; ++a)
        c *= n;
    return c;
}

} // namespace granvox
