/// @file term.hpp  The energy-term concept: what a scene (scene/basic_scene.hpp) calls on each of
/// its terms. A term is a value: it carries its own data (a potential and its neighbour list, a
/// list of bonds with their rest lengths) and sees the state through a scene_view.
#pragma once

#include <concepts>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "granvox/core/dimension.hpp"
#include "granvox/energy/contact.hpp"

namespace granvox {

/// Which terms a strain derivative sums: the material ones (the grains' stress and the stress
/// definition of C), the others (the shape energy of flexible walls) or every term (the relaxed
/// total energy, the energy definition of C).
enum class term_set { material, structure, every };

/// A term of the energy U(x, F) of a scene, over View (scene_view of the scene's boundary).
/// Each call, and why the scene needs it:
/// - `material`: whether the term belongs to the packing (its dU/dF is the grains' stress and
///   enters the elastic tensor) or holds it (the shape energy of flexible walls: felt by the
///   relaxation, not part of the stress);
/// - `translation_invariant`: whether U is unchanged when every point of the scene (grains or
///   nodes, not the boundary's vertices) moves by one vector (the scene's null space has the D
///   translations only if the space and every term allow them);
/// - `rotation_invariant`: the same for a rotation of every point about any centre, in a space
///   without images (the null space has the D (D - 1) / 2 rotations, at a balanced state, only
///   where the boundary and every term allow them: points that nothing holds,
///   boundary/unbounded.hpp; a periodic cell does not, as the images do not turn);
/// - `contact_term`: whether its contacts come and go with the state (overlaps), so that a point
///   with fewer than D + 1 of them is a rattler; permanent interactions (bonds) are not;
/// - energy and energy_gradient: the minimisers' objective (the gradient is added to g, a state
///   vector);
/// - add_hessian: d2U/dx dx as triplets (minimisers, linear response);
/// - add_strain_gradient, add_strain_hessian, add_mixed_hessian: dU/dF, d2U/dF dF and
///   d2U/dx dF at F = I for x -> F x of every point (stress and the elastic tensor);
/// - add_contacts: what the contact network and the rattler test see.
template <class Term, class View, int D, class T>
concept energy_term = requires(Term& t, const View& v, Eigen::Matrix<T, Eigen::Dynamic, 1>& g,
                               std::vector<Eigen::Triplet<T>>& trip, mat<D, T>& g1,
                               Eigen::Matrix<T, D * D, D * D>& g2,
                               Eigen::Matrix<T, Eigen::Dynamic, D * D>& xi,
                               std::vector<contact<D, T>>& c) {
    { Term::material } -> std::convertible_to<bool>;
    { Term::translation_invariant } -> std::convertible_to<bool>;
    { Term::rotation_invariant } -> std::convertible_to<bool>;
    { Term::contact_term } -> std::convertible_to<bool>;
    { t.energy(v) } -> std::convertible_to<T>;
    { t.energy_gradient(v, g) } -> std::convertible_to<T>;
    t.add_hessian(v, trip);
    t.add_strain_gradient(v, g1);
    t.add_strain_hessian(v, g2);
    t.add_mixed_hessian(v, xi);
    t.add_contacts(v, c);
};

} // namespace granvox
