/// @file walled_scene.hpp  Grains held by walls: fixed (FIX) and flexible (FLEX) voxels.
#pragma once

#include "granvox/boundary/walls.hpp"
#include "granvox/scene/scene.hpp"

namespace granvox {

/// Grains in a voxel (or mesh) with fixed walls.
template <int D, class Potential = harmonic, real_scalar T = double>
requires spatial_dimension<D> && pair_potential<Potential, T>
using fixed_scene = scene<fixed_walls<D, T>, Potential>;

/// Grains in a voxel (or mesh) with flexible walls.
template <int D, class Potential = harmonic, real_scalar T = double>
requires spatial_dimension<D> && pair_potential<Potential, T>
using flexible_scene = scene<flexible_walls<D, T>, Potential>;

} // namespace granvox
