/// @file fields.hpp  A result as a table of named fields: the one list from which granvox's JSON,
/// HDF5 and text outputs of that result are all generated, so that they cannot drift apart.
///
///   std::vector<field> t;
///   t.push_back({"pressure", 1e-4});
///   t.push_back({"C_stress", Eigen::MatrixXd(C)});
///   io::to_json(t); io::write_fields(group, t);   // granvox/io/fields.hpp
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace granvox {

/// What a field holds: a flag, a count, a number, a text, a matrix, a vector, or a list of texts.
using field_value = std::variant<bool, std::int64_t, double, std::string, Eigen::MatrixXd,
                                 Eigen::VectorXd, std::vector<std::string>>;

/// One named entry of a result.
struct field {
    std::string name;
    field_value value;
};

/// The field named `name`, or nullptr.
inline const field_value* find_field(const std::vector<field>& table, std::string_view name) {
    for (const field& f : table)
        if (f.name == name)
            return &f.value;
    return nullptr;
}

} // namespace granvox
