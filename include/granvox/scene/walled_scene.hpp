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

/// The rest shape of a flexible scene's walls: its shape term's strengths, springs and rest values
/// (by default the mesh as built, FLEX springs off the faces of the xy plane).
template <int D, class T, class Potential>
wall_shape<D, T>& rest_shape(scene<flexible_walls<D, T>, Potential>& s) {
    return s.template term_of<shape_term<D, T>>().shape();
}
template <int D, class T, class Potential>
const wall_shape<D, T>& rest_shape(const scene<flexible_walls<D, T>, Potential>& s) {
    return s.template term_of<shape_term<D, T>>().shape();
}

} // namespace granvox
