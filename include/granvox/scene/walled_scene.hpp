/// @file walled_scene.hpp  Grains held by walls: fixed (FIX) and flexible (FLEX) voxels.
#pragma once

#include <tuple>
#include <type_traits>

#include "granvox/boundary/walls.hpp"
#include "granvox/energy/shape_term.hpp"
#include "granvox/energy/wall_term.hpp"
#include "granvox/scene/scene.hpp"

namespace granvox {

/// Walls add the grain-wall term and, when flexible, the shape term of their vertices.
template <int D, class T, bool Flexible, class Potential>
struct boundary_terms<walls<D, T, Flexible>, Potential> {
    using type =
        std::conditional_t<Flexible, std::tuple<wall_term<D, T, Potential>, shape_term<D, T>>,
                           std::tuple<wall_term<D, T, Potential>>>;
};

/// Grains in a voxel (or mesh) with fixed walls.
template <int D, class Potential = harmonic, real_scalar T = double>
requires spatial_dimension<D> && pair_potential<Potential, T>
using fixed_scene = scene<fixed_walls<D, T>, Potential>;

/// Grains in a voxel (or mesh) with flexible walls.
template <int D, class Potential = harmonic, real_scalar T = double>
requires spatial_dimension<D> && pair_potential<Potential, T>
using flexible_scene = scene<flexible_walls<D, T>, Potential>;

} // namespace granvox
