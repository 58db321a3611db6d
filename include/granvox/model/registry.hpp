/// @file registry.hpp  The model registry: `models` is the one list of everything granvox builds
/// and stores, each entry a type of its model file: the packing boundaries (a periodic cell
/// "pbc", fixed walls "fix", flexible walls "flex": model/packing_boundaries.hpp) and the spring
/// network (model/spring_network.hpp). An entry gives its `name`, the `record` a file holds it as
/// (the stored group's attribute `model`: "packing" for every packing boundary), the
/// `default_group` a reader looks for, and its scene. Everything that dispatches on a model takes
/// it from here: the option checks and jam and sweep (`packing_boundaries`, the entries whose
/// record is a packing, and `with_packing_boundary`), the records' boundary name
/// (`boundary_name_of`), the reader of stored models (io/stored_model.hpp, which reads every
/// `record_models`) and the Python module's type over every packing.
///
///   with_packing_boundary("flex", [&]<class M>() { typename M::template scene<3, harmonic> s; });
#pragma once

#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "granvox/core/enum_names.hpp"
#include "granvox/model/packing_boundaries.hpp"
#include "granvox/model/spring_network.hpp"
#include "granvox/potential/names.hpp"

namespace granvox::model {

/// Every model: the one list.
using models =
    std::tuple<periodic_boundary, fixed_boundary, flexible_boundary, spring_network_model>;

/// Whether model M is stored as a packing record (grains and a boundary).
template <class M>
inline constexpr bool is_packing_boundary = M::record == packing_record_name;

namespace detail {

template <template <class> class Keep, class List>
struct filter;
template <template <class> class Keep>
struct filter<Keep, std::tuple<>> {
    using type = std::tuple<>;
};
template <template <class> class Keep, class M, class... Rest>
struct filter<Keep, std::tuple<M, Rest...>> {
    using rest = typename filter<Keep, std::tuple<Rest...>>::type;
    using type = std::conditional_t<
        Keep<M>::value,
        decltype(std::tuple_cat(std::declval<std::tuple<M>>(), std::declval<rest>())), rest>;
};
template <class M>
struct keeps_packing : std::bool_constant<is_packing_boundary<M>> {};

} // namespace detail

/// Every boundary a packing can have: the models stored as packings, in registry order.
using packing_boundaries = typename detail::filter<detail::keeps_packing, models>::type;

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

namespace detail {
/// Whether model I is the first in registry order that is stored as its record.
template <std::size_t I>
constexpr bool first_of_its_record() {
    return []<std::size_t... J>(std::index_sequence<J...>) {
        return (
            (std::tuple_element_t<J, models>::record != std::tuple_element_t<I, models>::record) &&
            ...);
    }
    (std::make_index_sequence<I>{});
}
template <std::size_t... I>
constexpr auto first_of_records(std::index_sequence<I...>) {
    return std::tuple_cat(
        std::conditional_t<first_of_its_record<I>(), std::tuple<std::tuple_element_t<I, models>>,
                           std::tuple<>>{}...);
}
} // namespace detail

/// One model per record a file can hold, the first stored as it in registry order
/// (periodic_boundary for "packing", spring_network_model for "spring_network"): what the reader
/// of stored models dispatches on (io/stored_model.hpp).
using record_models =
    decltype(detail::first_of_records(std::make_index_sequence<std::tuple_size_v<models>>{}));

/// Calls f.template operator()<M>() for every M of record_models, in order.
template <class F>
void for_each_record(F&& f) {
    [&]<class... M>(std::tuple<M...>*) {
        (f.template operator()<M>(), ...);
    }(static_cast<record_models*>(nullptr));
}

} // namespace granvox::model
