/// @file elastic_analysis.hpp  The elastic analysis as the CLI (`granvox elastic-analysis`) and
/// Python (granvox.elastic_analysis, granvox.crystal_symmetry) run it: the field table of one
/// tensor of either dimension, and the symmetry classes found for the crystal database against
/// the declared ones.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/fields.hpp"
#include "granvox/io/crystal_db.hpp"
#include "granvox/tensor/elastic_analysis.hpp"

namespace granvox::workflow {

/// The fields (tensor/elastic_analysis.hpp, visit_fields) of the analysis of one Voigt matrix
/// whose size (3 x 3 or 6 x 6) gives its dimension.
inline std::vector<field> elastic_analysis_fields(const Eigen::MatrixXd& C,
                                                  const elastic_analysis_options& o) {
    std::vector<field> table;
    if (C.rows() == 3 && C.cols() == 3)
        append_fields(table, analyse_elasticity<2>(voigt_matrix<2, double>(C), o));
    else if (C.rows() == 6 && C.cols() == 6)
        append_fields(table, analyse_elasticity<3>(voigt_matrix<3, double>(C), o));
    else
        throw std::invalid_argument("an elastic tensor is a 3 x 3 (2D) or 6 x 6 (3D) Voigt matrix, "
                                    "got " +
                                    std::to_string(C.rows()) + " x " + std::to_string(C.cols()));
    return table;
}

/// The symmetry class found for each crystal of the database (most_symmetric_class at
/// o.symmetry_tolerance) against its declared crystal system, as a field table: tensors,
/// symmetry_tolerance, recovered (found = declared), more_symmetric (found has fewer constants
/// than declared: a tensor closer than the tolerance to a higher class), less_symmetric,
/// other (as many constants, another class: tetragonal for trigonal or back), declared and
/// found (the class names of the rows and columns) and confusion (declared x found counts),
/// misses (material ids found less symmetric than declared) and seconds_per_tensor.
inline std::vector<field> crystal_symmetry_fields(const std::vector<io::crystal_record>& records,
                                                  const elastic_analysis_options& o) {
    o.check();
    const auto& classes = symmetry_classes<3>();
    std::vector<std::string> declared, found;
    for (const auto s : io::all_crystal_systems)
        declared.emplace_back(io::to_string(s));
    for (const auto& c : classes)
        found.emplace_back(to_string(c.id));
    auto index_of = [](const std::vector<std::string>& names, std::string_view name) {
        for (std::size_t k = 0; k < names.size(); ++k)
            if (names[k] == name)
                return int(k);
        throw std::logic_error("crystal_symmetry_fields: no class " + std::string(name));
    };
    auto constants_of = [&](std::string_view name) {
        return classes[std::size_t(index_of(found, name))].constants;
    };
    Eigen::MatrixXd confusion =
        Eigen::MatrixXd::Zero(Eigen::Index(declared.size()), Eigen::Index(found.size()));
    long recovered = 0, more = 0, less = 0, other = 0;
    std::vector<std::string> misses;
    const auto start = std::chrono::steady_clock::now();
    for (const auto& r : records) {
        const std::string d(io::to_string(io::crystal_system_of(r.space_group)));
        std::vector<closest_tensor<3>> closest;
        try {
            closest = closest_symmetric_tensors<3>(r.elastic_tensor);
        } catch (const std::invalid_argument& e) { // which crystal
            throw std::invalid_argument("crystal " + r.material_id + ": " + e.what());
        }
        const std::string f(to_string(most_symmetric_class<3>(closest, o.symmetry_tolerance)));
        confusion(index_of(declared, d), index_of(found, f)) += 1;
        const int cd = constants_of(d), cf = constants_of(f);
        if (f == d)
            ++recovered;
        else if (cf < cd)
            ++more;
        else if (cf > cd) {
            ++less;
            misses.push_back(r.material_id);
        } else
            ++other;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::vector<field> t;
    field_writer w(t);
    w.count("tensors", long(records.size()));
    w.number("symmetry_tolerance", o.symmetry_tolerance);
    w.count("recovered", recovered);
    w.count("more_symmetric", more);
    w.count("less_symmetric", less);
    w.count("other", other);
    w.texts("declared", declared);
    w.texts("found", found);
    w.matrix("confusion", confusion);
    w.texts("misses", misses);
    w.number("seconds_per_tensor", records.empty() ? 0.0 : seconds / double(records.size()));
    return t;
}

} // namespace granvox::workflow
