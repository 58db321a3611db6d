/// @file scene.hpp  A packing scene: grains inside a boundary with a pair potential, selected by
/// a compile-time boundary policy and pair potential. It is the basic_scene (basic_scene.hpp) of
/// the grain-grain pair term over the boundary's geometry followed by the boundary's own terms
/// (none for a periodic cell; grain-wall for walls, and the shape energy for flexible walls).
/// Minimisers, pressure control and the elastic-tensor methods see only basic_scene's interface.
#pragma once

#include <tuple>
#include <type_traits>
#include <utility>

#include "granvox/boundary/periodic.hpp"
#include "granvox/energy/pair_term.hpp"
#include "granvox/scene/basic_scene.hpp"

namespace granvox {

/// The energy terms that a packing scene over Boundary adds to the pair term, as a std::tuple:
/// none for a periodic cell; the walls' are composed where walled scenes are
/// (scene/walled_scene.hpp). Undefined for a boundary nobody composed a scene for.
template <class Boundary, class Potential>
struct boundary_terms;
template <int D, class T, class Potential>
struct boundary_terms<periodic<D, T>, Potential> {
    using type = std::tuple<>;
};

namespace detail {
/// basic_scene<Boundary, Pair, the boundary's terms...>.
template <class Boundary, class Pair, class BoundaryTerms>
struct grain_scene_base;
template <class Boundary, class Pair, class... BoundaryTerms>
struct grain_scene_base<Boundary, Pair, std::tuple<BoundaryTerms...>> {
    using type = basic_scene<Boundary, Pair, BoundaryTerms...>;
};
} // namespace detail

/// Grains inside a boundary with a pair potential: the pair term over the boundary's geometry,
/// then boundary_terms<Boundary, Potential>. Satisfies minimize::objective.
template <boundary_policy Boundary, class Potential = harmonic>
requires pair_potential<Potential, typename Boundary::scalar>
class scene
    : public detail::grain_scene_base<Boundary,
                                      pair_term<Boundary::dim, typename Boundary::scalar, Potential,
                                                typename Boundary::geometry_type>,
                                      typename boundary_terms<Boundary, Potential>::type>::type {
    using T = typename Boundary::scalar;
    static constexpr int D = Boundary::dim;

  public:
    using potential_type = Potential;
    using pair_type = pair_term<Boundary::dim, typename Boundary::scalar, Potential,
                                typename Boundary::geometry_type>;
    using base_type =
        typename detail::grain_scene_base<Boundary, pair_type,
                                          typename boundary_terms<Boundary, Potential>::type>::type;
    using typename base_type::dof_vector;
    using typename base_type::radius_vector;
    using typename base_type::scalar;

    scene(Boundary b, radius_vector radius, Potential pot = {}, T skin = T(0.3),
          neighbour_method method = neighbour_method::automatic)
        : base_type(make(std::move(b), std::move(radius), pot, skin, method)) {}

    /// The grain-grain term (term 0).
    const pair_type& pair() const { return this->template term<0>(); }

  private:
    static base_type make(Boundary b, radius_vector radius, const Potential& pot, T skin,
                          neighbour_method method) {
        if (radius.size() < 1)
            throw std::invalid_argument("a scene needs at least one grain");
        if (!(radius.minCoeff() > T(0)))
            throw std::invalid_argument("grain radii must be positive");
        return [&]<class... BoundaryTerms>(std::tuple<BoundaryTerms...>*) {
            std::tuple<BoundaryTerms...> terms{make_term<BoundaryTerms>(pot, b)...};
            return std::apply(
                [&](auto&... t) {
                    return base_type(std::move(b), std::move(radius), pair_type(pot, skin, method),
                                     std::move(t)...);
                },
                terms);
        }(static_cast<typename boundary_terms<Boundary, Potential>::type*>(nullptr));
    }
    /// A boundary term from the potential (the grain-wall term), from the boundary's mesh (the
    /// shape term: the rest shape of the walls as built) or default.
    template <class Term>
    static Term make_term(const Potential& pot, const Boundary& b) {
        if constexpr (std::is_constructible_v<Term, Potential>)
            return Term(pot);
        else if constexpr (requires { Term(b.mesh()); })
            return Term(b.mesh());
        else
            return Term{};
    }
};

/// Grains in a periodic cell.
template <int D, class Potential = harmonic, real_scalar T = double>
requires spatial_dimension<D> && pair_potential<Potential, T>
using periodic_scene = scene<periodic<D, T>, Potential>;

} // namespace granvox
