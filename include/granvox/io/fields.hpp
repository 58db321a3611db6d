/// @file fields.hpp  A field table (core/fields.hpp) written as JSON or into an HDF5 group, by one
/// rule each, so every output of a result carries the same fields under the same names.
///
/// JSON: flags as booleans, counts as integers, numbers as numbers (null when not finite), texts
/// as strings, matrices as arrays of rows, vectors, count lists and text lists as arrays.
/// HDF5: matrices and vectors as float64 datasets (matrices row-major), count lists as int64
/// datasets, everything else as an attribute of the group: numbers float64, counts int64, flags
/// int64 0/1, texts strings, text lists one string joined by "; ".
#pragma once

#include <cmath>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "granvox/core/fields.hpp"
#include "granvox/io/hdf5.hpp"

namespace granvox::io {

/// A JSON number, or null when x is not finite (JSON has no NaN or infinity).
inline nlohmann::json json_number(double x) {
    return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

/// The JSON of one value.
inline nlohmann::json to_json(const field_value& value) {
    return std::visit(
        [](const auto& v) -> nlohmann::json {
            using V = std::decay_t<decltype(v)>;
            constexpr auto number = json_number;
            if constexpr (std::is_same_v<V, double>) {
                return number(v);
            } else if constexpr (std::is_same_v<V, Eigen::MatrixXd>) {
                nlohmann::json rows = nlohmann::json::array();
                for (Eigen::Index m = 0; m < v.rows(); ++m) {
                    nlohmann::json row = nlohmann::json::array();
                    for (Eigen::Index n = 0; n < v.cols(); ++n)
                        row.push_back(number(v(m, n)));
                    rows.push_back(row);
                }
                return rows;
            } else if constexpr (std::is_same_v<V, Eigen::VectorXd>) {
                nlohmann::json a = nlohmann::json::array();
                for (Eigen::Index k = 0; k < v.size(); ++k)
                    a.push_back(number(v[k]));
                return a;
            } else {
                return v;
            }
        },
        value);
}

/// The table as one JSON object, in table order.
inline nlohmann::json to_json(const std::vector<field>& table) {
    nlohmann::json j = nlohmann::json::object();
    for (const field& f : table)
        j[f.name] = to_json(f.value);
    return j;
}

/// Writes the table into `group` (datasets and attributes as the file comment says), replacing
/// attributes and datasets of the same names.
inline void write_fields(h5_group& group, const std::vector<field>& table) {
    for (const field& f : table) {
        std::visit(
            [&](const auto& v) {
                using V = std::decay_t<decltype(v)>;
                if constexpr (std::is_same_v<V, Eigen::MatrixXd> ||
                              std::is_same_v<V, Eigen::VectorXd> ||
                              std::is_same_v<V, std::vector<std::int64_t>>) {
                    if (group.exists(f.name))
                        group.remove(f.name);
                    group.write_dataset(f.name, v);
                } else if constexpr (std::is_same_v<V, bool>) {
                    group.set_attribute(f.name, std::int64_t(v ? 1 : 0));
                } else if constexpr (std::is_same_v<V, std::vector<std::string>>) {
                    std::string joined;
                    for (const auto& s : v)
                        joined += (joined.empty() ? "" : "; ") + s;
                    group.set_attribute(f.name, joined);
                } else {
                    group.set_attribute(f.name, v);
                }
            },
            f.value);
    }
}

} // namespace granvox::io
