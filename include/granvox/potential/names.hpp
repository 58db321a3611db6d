/// @file names.hpp  The pair potentials that files, options and configurations may name (those
/// the project compiles scenes for, instances.hpp), and those walls are built for: the one
/// list every reader and option check uses.
#pragma once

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

} // namespace granvox
