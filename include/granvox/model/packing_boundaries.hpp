/// @file packing_boundaries.hpp  The boundaries a packing of grains can have, as one registry:
/// a periodic cell ("pbc"), fixed walls ("fix") and flexible walls ("flex"), voxels or
/// tessellations of them. Each model gives its name (the records' `boundary`, the CLI's
/// --boundary, Python's boundary=), the potentials it is built for, its scene for a dimension and
/// a potential, what it holds besides the grains (walls; the cell's scale that the enthalpy
/// protocol relaxes) and how a jamming starts in it. `packing_boundaries` is the only list of
/// them: the option checks, jam and sweep, the records' boundary name, the reader of stored
/// packings and the Python module's type over every packing all take it from here.
///
///   with_packing_boundary("flex", [&]<class M>() { typename M::template scene<3, harmonic> s; });
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include <Eigen/Dense>

#include "granvox/core/enum_names.hpp"
#include "granvox/packing/jamming.hpp"
#include "granvox/packing/voxel_start.hpp"
#include "granvox/potential/names.hpp"
#include "granvox/scene/periodic_scene.hpp"
#include "granvox/scene/walled_scene.hpp"

namespace granvox::model {

/// The voxel a walled jamming starts in: its unit-edge shape (scaled to the starting fraction),
/// the grain-wall energy's form and the FLEX plane (faces without diagonal springs).
template <int D>
struct voxel_spec {
    mat<D, double> shape = mat<D, double>::Identity();
    wall_form form = wall_form::per_triangle;
    voxel_plane plane = voxel_plane::xy;
};

/// Grains in a periodic cell, any named potential; the cell's scale is what the enthalpy
/// protocol relaxes.
struct periodic_boundary {
    static constexpr std::string_view name = "pbc";
    using potentials = named_potentials;
    static constexpr bool walled = false;
    static constexpr bool has_cell_scale = true;
    template <int D, class P>
    using scene = periodic_scene<D, P, double>;

    /// A cube of packing fraction phi with the grains placed at random (seeded).
    template <int D, class P>
    static std::pair<scene<D, P>, Eigen::VectorXd> start(const Eigen::VectorXd& radius, double phi,
                                                         const voxel_spec<D>&, std::uint64_t seed) {
        const auto box = cube_for_fraction<D, double>(radius, phi);
        Eigen::VectorXd x = random_positions<D, double>(box, int(radius.size()), seed);
        return {scene<D, P>(box, radius), std::move(x)};
    }
};

/// Grains in held walls (the paper's FIX voxels and their tessellations), harmonic.
struct fixed_boundary {
    static constexpr std::string_view name = "fix";
    using potentials = wall_potentials;
    static constexpr bool walled = true;
    static constexpr bool has_cell_scale = false;
    template <int D, class P>
    using scene = fixed_scene<D, P, double>;

    /// The voxel of v's shape at fraction phi with the grains placed at random (voxel_start).
    template <int D, class P>
    static std::pair<scene<D, P>, Eigen::VectorXd>
    start(const Eigen::VectorXd& radius, double phi, const voxel_spec<D>& v, std::uint64_t seed) {
        return voxel_start<scene<D, P>>(radius, phi, v.shape, seed, v.form);
    }
};

/// Grains in flexible walls (the paper's FLEX voxels: edge springs, bending hinges, no diagonal
/// springs on the faces of the FLEX plane), harmonic; a jamming starts with every vertex free.
struct flexible_boundary {
    static constexpr std::string_view name = "flex";
    using potentials = wall_potentials;
    static constexpr bool walled = true;
    static constexpr bool has_cell_scale = false;
    template <int D, class P>
    using scene = flexible_scene<D, P, double>;

    template <int D, class P>
    static std::pair<scene<D, P>, Eigen::VectorXd>
    start(const Eigen::VectorXd& radius, double phi, const voxel_spec<D>& v, std::uint64_t seed) {
        return voxel_start<scene<D, P>>(radius, phi, v.shape, seed, v.form, v.plane);
    }
};

/// Every boundary a packing can have: the one list.
using packing_boundaries = std::tuple<periodic_boundary, fixed_boundary, flexible_boundary>;

namespace detail {

template <class... M, std::size_t... K>
constexpr auto boundary_names_of(std::tuple<M...>*, std::index_sequence<K...>) {
    return enum_names<std::size_t, sizeof...(M)>{"boundary", {{{K, M::name}...}}};
}

template <class P, class List>
struct lists_potential;
template <class P, class... Q>
struct lists_potential<P, std::tuple<Q...>> : std::bool_constant<(std::is_same_v<P, Q> || ...)> {};

template <class Scene, class Model, class... P>
constexpr bool scene_of_model(std::tuple<P...>*) {
    return (std::is_same_v<Scene, typename Model::template scene<Scene::dim, P>> || ...);
}

} // namespace detail

/// The boundaries' names, in registry order: "boundary must be pbc, fix or flex" and the index
/// of each in packing_boundaries.
inline constexpr auto packing_boundary_names =
    detail::boundary_names_of(static_cast<packing_boundaries*>(nullptr),
                              std::make_index_sequence<std::tuple_size_v<packing_boundaries>>{});

/// Whether boundary model M is built for potential P.
template <class M, class P>
inline constexpr bool builds_potential = detail::lists_potential<P, typename M::potentials>::value;

namespace detail {

template <std::size_t I, class F>
decltype(auto) with_boundary_at(std::size_t k, F& f) {
    using M = std::tuple_element_t<I, packing_boundaries>;
    if constexpr (I + 1 == std::tuple_size_v<packing_boundaries>) {
        return f.template operator()<M>();
    } else {
        if (k == I)
            return f.template operator()<M>();
        return with_boundary_at<I + 1>(k, f);
    }
}

} // namespace detail

/// Calls f.template operator()<M>() for the boundary model M named `name` (f returns one type
/// for every model); throws parameter_error "{boundary} must be pbc, fix or flex, got '...'"
/// for another name.
template <class F>
decltype(auto) with_packing_boundary(std::string_view name, F&& f) {
    return detail::with_boundary_at<0>(packing_boundary_names.parse_option("boundary", name), f);
}

/// The model named `name` (checked as with_packing_boundary checks it): whether it is walled,
/// whether it has a cell scale.
inline bool boundary_walled(std::string_view name) {
    return with_packing_boundary(name, []<class M>() { return M::walled; });
}
inline bool boundary_has_cell_scale(std::string_view name) {
    return with_packing_boundary(name, []<class M>() { return M::has_cell_scale; });
}

/// Whether the boundary named `boundary` is built for the potential named `potential`, and the
/// potentials it is built for ("harmonic or hertzian", "harmonic").
inline bool boundary_takes(std::string_view boundary, std::string_view potential) {
    return with_packing_boundary(
        boundary, [&]<class M>() { return names_potential<typename M::potentials>(potential); });
}
inline std::string boundary_potentials(std::string_view boundary) {
    return with_packing_boundary(
        boundary, []<class M>() { return potential_choices<typename M::potentials>(); });
}

/// The boundary model whose scene Scene is: "pbc", "fix" or "flex"; empty for a scene of no
/// packing boundary (io::set_state_fields refuses that at compile time).
template <class Scene>
constexpr std::string_view boundary_name_of() {
    std::string_view out;
    [&]<class... M>(std::tuple<M...>*) {
        ((detail::scene_of_model<Scene, M>(static_cast<named_potentials*>(nullptr))
              ? void(out = M::name)
              : void()),
         ...);
    }(static_cast<packing_boundaries*>(nullptr));
    return out;
}

} // namespace granvox::model
