/// @file fields.hpp  A result as a table of named fields: the one list from which granvox's JSON,
/// HDF5 and text outputs of that result are all generated, so that they cannot drift apart.
///
///   std::vector<field> t;
///   t.push_back({"pressure", 1e-4});
///   t.push_back({"C_stress", Eigen::MatrixXd(C)});
///   io::to_json(t); io::write_fields(group, t);   // granvox/io/fields.hpp
#pragma once

#include <cstdint>
#include <iterator>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace granvox {

/// What a field holds: a flag, a count, a number, a text, a matrix, a vector, a list of texts,
/// or a list of counts (indices: integers stay integers).
using field_value =
    std::variant<bool, std::int64_t, double, std::string, Eigen::MatrixXd, Eigen::VectorXd,
                 std::vector<std::string>, std::vector<std::int64_t>>;

/// One named entry of a result.
struct field {
    std::string name;
    field_value value;
};

/// Appends fields to a table, each value converted to its kind (numbers to double, counts to
/// int64, matrices and vectors of any scalar to double).
class field_writer {
  public:
    explicit field_writer(std::vector<field>& table) : table_(table) {}

    void text(const char* name, std::string_view v) { table_.push_back({name, std::string(v)}); }
    void texts(const char* name, std::vector<std::string> v) {
        table_.push_back({name, std::move(v)});
    }
    void flag(const char* name, bool v) { table_.push_back({name, v}); }
    void count(const char* name, long v) { table_.push_back({name, std::int64_t(v)}); }
    template <class T>
    void number(const char* name, T v) {
        table_.push_back({name, double(v)});
    }
    template <class M>
    void matrix(const char* name, const M& m) {
        table_.push_back({name, Eigen::MatrixXd(m.template cast<double>())});
    }
    template <class V>
    void vector(const char* name, const V& v) {
        table_.push_back({name, Eigen::VectorXd(v.template cast<double>())});
    }
    /// A list of integers (indices, counts), kept as integers.
    template <class Range>
    void counts(const char* name, const Range& v) {
        table_.push_back({name, std::vector<std::int64_t>(std::begin(v), std::end(v))});
    }

  private:
    std::vector<field>& table_;
};

/// The field named `name`, or nullptr.
inline const field_value* find_field(const std::vector<field>& table, std::string_view name) {
    for (const field& f : table)
        if (f.name == name)
            return &f.value;
    return nullptr;
}

} // namespace granvox
