/// @file enum_names.hpp  The names of an enumeration's values, both ways, from one table: what
/// the command line accepts, JSON and HDF5 attributes record, and error messages list.
///
///   inline constexpr enum_names<definition, 2> definition_names{
///       "modulus definition", {{{definition::energy, "energy"}, {definition::stress, "stress"}}}};
///   definition_names.name(definition::energy) == "energy";
///   definition_names.parse("strain");  // throws std::invalid_argument:
///                                      // unknown modulus definition 'strain' (expected energy or
///                                      stress)
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "granvox/core/parameter_error.hpp"

namespace granvox {

template <class E, std::size_t K>
struct enum_names {
    std::string_view what; ///< what the values are, for messages ("modulus definition")
    std::array<std::pair<E, std::string_view>, K> table;

    /// The name of e ("?" for a value not in the table).
    constexpr std::string_view name(E e) const {
        for (const auto& [v, n] : table)
            if (v == e)
                return n;
        return "?";
    }

    /// "a, b or c".
    std::string expected() const {
        std::string out;
        for (std::size_t k = 0; k < K; ++k) {
            if (k > 0)
                out += k + 1 == K ? " or " : ", ";
            out += table[k].second;
        }
        return out;
    }

    /// "a | b | c", as option help texts list them.
    std::string choices() const {
        std::string out;
        for (std::size_t k = 0; k < K; ++k)
            out += (k > 0 ? " | " : "") + std::string(table[k].second);
        return out;
    }

    /// The value named s; throws std::invalid_argument naming what and the accepted names.
    E parse(std::string_view s) const {
        if (const E* v = find(s))
            return *v;
        throw std::invalid_argument("unknown " + std::string(what) + " '" + std::string(s) +
                                    "' (expected " + expected() + ")");
    }

    /// The value named s, given as the parameter `name` ("boundary"); throws parameter_error
    /// "{name} must be a, b or c, got 's'" (spelled --boundary on the command line, boundary in
    /// Python).
    E parse_option(std::string_view name, std::string_view s) const {
        if (const E* v = find(s))
            return *v;
        throw parameter_error("{" + std::string(name) + "} must be " + expected() + ", got '" +
                              std::string(s) + "'");
    }

    /// The value named s, or null.
    constexpr const E* find(std::string_view s) const {
        for (const auto& entry : table)
            if (entry.second == s)
                return &entry.first;
        return nullptr;
    }
};

} // namespace granvox
