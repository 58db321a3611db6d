/// @file names.hpp  The pair potentials that files, options and configurations may name (those
/// the project compiles scenes for, instances.hpp), and those walls are built for: the one
/// list every reader and option check uses.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>

#include "granvox/potential/pair_potential.hpp"

namespace granvox {

/// Potentials a packing may have: periodic cells take either.
using named_potentials = std::tuple<harmonic, hertzian>;
/// Potentials walls (FIX, FLEX, tessellations) are built for.
using wall_potentials = std::tuple<harmonic>;

/// Whether `name` is the name() of a potential of List.
template <class List = named_potentials>
bool names_potential(std::string_view name) {
    return std::apply([&](auto... p) { return ((name == decltype(p)::name()) || ...); }, List{});
}

/// The names of List's potentials for a message: "harmonic or hertzian", "harmonic".
template <class List = named_potentials>
std::string potential_choices() {
    std::string out;
    std::size_t k = 0;
    constexpr std::size_t n = std::tuple_size_v<List>;
    std::apply(
        [&](auto... p) {
            ((out +=
              (k == 0 ? "" : (k + 1 == n ? " or " : ", ")) + std::string(decltype(p)::name()),
              ++k),
             ...);
        },
        List{});
    return out;
}

namespace detail {

template <std::size_t I, class List, class F>
decltype(auto) with_potential_at(std::string_view name, F& f) {
    using P = std::tuple_element_t<I, List>;
    if constexpr (I + 1 == std::tuple_size_v<List>) {
        if (name != P::name())
            throw std::invalid_argument("unknown potential '" + std::string(name) + "' (expected " +
                                        potential_choices<List>() + ")");
        return f.template operator()<P>();
    } else {
        if (name == P::name())
            return f.template operator()<P>();
        return with_potential_at<I + 1, List>(name, f);
    }
}

} // namespace detail

/// Calls f.template operator()<P>() for the potential P of List named `name` (f returns one type
/// for every potential); throws std::invalid_argument for another name (callers check names
/// first, with their own message).
template <class List = named_potentials, class F>
decltype(auto) with_named_potential(std::string_view name, F&& f) {
    return detail::with_potential_at<0, List>(name, f);
}

} // namespace granvox
