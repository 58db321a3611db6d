/// @file view.hpp  What an energy term sees of a state: the grains (positions, radii and the
/// geometry they live in) and, for terms of the walls, every boundary vertex with its place in the
/// state vector.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "granvox/boundary/periodic.hpp"
#include "granvox/core/dimension.hpp"

namespace granvox {

/// Grain positions (D x N, unwrapped), radii and the geometry (periodic cell or open space).
template <int D, class T, class Geometry = periodic<D, T>>
struct grain_view {
    Eigen::Map<const Eigen::Matrix<T, D, Eigen::Dynamic>> x;
    const Eigen::Matrix<T, Eigen::Dynamic, 1>& radius;
    const Geometry& box;
};

/// The grains, the boundary and the current position of every boundary vertex. Vertex v's
/// coordinates are at vertex_dof[v] .. + D - 1 of the state, or held (-1): not in the state, fixed
/// while the free coordinates relax, moved only by an affine deformation.
template <int D, class T, class Boundary>
struct scene_view {
    grain_view<D, T, typename Boundary::geometry_type> grains;
    const Boundary& boundary;
    const Eigen::Matrix<T, D, Eigen::Dynamic>& vertices;
    const std::vector<int>& vertex_dof;
};

} // namespace granvox
