/// @file voxel_start.hpp  The random start of a packing in one voxel: the voxel of a given shape
/// scaled to a packing fraction, grains placed uniformly inside it, and for flexible walls every
/// vertex free (the paper's FLEX protocol relaxes them while jamming).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "granvox/packing/jamming.hpp"
#include "granvox/scene/walled_scene.hpp"

namespace granvox {

/// Scene (fixed_scene or flexible_scene) with grains of radii `radius` in the voxel with edge
/// vectors `shape` (any scale) scaled to packing fraction phi, positions random_positions(seed).
/// Flexible walls: the FLEX construction without springs on the diagonals of `plane`'s faces,
/// every vertex free (the state then holds them after the grains).
template <class Scene>
std::pair<Scene, typename Scene::dof_vector>
voxel_start(const typename Scene::radius_vector& radius, typename Scene::scalar phi,
            const mat<Scene::dim, typename Scene::scalar>& shape, std::uint64_t seed,
            wall_form form = wall_form::per_triangle, voxel_plane plane = voxel_plane::xy) {
    constexpr int D = Scene::dim;
    using T = typename Scene::scalar;
    using walls_type = typename Scene::boundary_type;
    const mat<D, T> h = cell_for_fraction<D, T>(radius, phi, shape);
    Scene s(walls_type::voxel(h, form), radius);
    auto x = random_positions<D, T>(h, int(radius.size()), seed);
    if constexpr (walls_type::flexible) {
        rest_shape(s) = wall_shape<D, T>::flex(s.boundary().mesh(), plane);
        x = s.set_free(x, std::vector<bool>(std::size_t(s.vertices()), true));
    }
    return {std::move(s), std::move(x)};
}

} // namespace granvox
