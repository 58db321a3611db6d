/// @file elastic_fit.hpp  The elastic tensor fitted to measurements, as the CLI
/// (`granvox elastic-fit`) and Python (granvox.fit_wave_moduli, granvox.fit_engineering_moduli)
/// run it: the measurements of either dimension, read from the JSON document the CLI takes
/// (docs/ANISOTROPY.md, "From measurements back to C"), and the field table of the fit.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "granvox/core/fields.hpp"
#include "granvox/io/error.hpp"
#include "granvox/tensor/elastic_inversion.hpp"
#include "granvox/tensor/report.hpp"

namespace granvox::workflow {

/// Measurements of one material, of either kind: wave moduli (directions and moduli, K x D; NaN
/// not measured) or Young's and shear moduli (young_directions K_E x D with young; shear_normals
/// and shear_directions K_G x D with shear).
struct fit_input {
    int dim = 3;
    bool waves = true;
    Eigen::MatrixXd directions, moduli;
    Eigen::MatrixXd young_directions, shear_normals, shear_directions;
    Eigen::VectorXd young, shear;
};

/// Wave moduli rho v^2 from speeds v (NaN stays NaN: not measured). Throws parameter_error for a
/// density not positive and finite, std::invalid_argument for a negative or infinite speed.
inline Eigen::MatrixXd wave_moduli_of_speeds(const Eigen::MatrixXd& speeds, double density) {
    require_positive("density", density);
    Eigen::MatrixXd m = speeds;
    for (Eigen::Index k = 0; k < m.size(); ++k) {
        const double v = m.data()[k];
        if (!std::isnan(v) && !(v >= 0 && std::isfinite(v)))
            throw std::invalid_argument("a wave speed must be >= 0 and finite, got " +
                                        granvox::detail::number_text(v));
        m.data()[k] = density * v * v;
    }
    return m;
}

namespace detail {

template <int D>
std::vector<vec<D, double>> rows_of(const Eigen::MatrixXd& m) {
    std::vector<vec<D, double>> out;
    for (Eigen::Index k = 0; k < m.rows(); ++k)
        out.push_back(m.row(k).transpose());
    return out;
}

inline void require_shape(const Eigen::MatrixXd& m, Eigen::Index rows, int dim, const char* name) {
    if (m.rows() != rows || m.cols() != dim)
        throw std::invalid_argument(std::string(name) + " must be " + std::to_string(rows) + " x " +
                                    std::to_string(dim) + ", got " + std::to_string(m.rows()) +
                                    " x " + std::to_string(m.cols()));
}

template <int D>
void fit_fields(const fit_input& in, const inversion_options& o, std::vector<field>& table) {
    elastic_fit<D> fit;
    field_writer w(table);
    if (in.waves) {
        require_shape(in.directions, in.directions.rows(), D, "directions");
        require_shape(in.moduli, in.directions.rows(), D, "moduli");
        wave_measurements<D> m;
        m.directions = rows_of<D>(in.directions);
        for (Eigen::Index k = 0; k < in.moduli.rows(); ++k) {
            std::array<double, D> a;
            for (int i = 0; i < D; ++i)
                a[std::size_t(i)] = in.moduli(k, i);
            m.moduli.push_back(a);
        }
        fit = fit_wave_moduli<D>(m, o);
        w.text("kind", "waves");
    } else {
        require_shape(in.young_directions, in.young.size(), D, "young_directions");
        require_shape(in.shear_normals, in.shear.size(), D, "shear_normals");
        require_shape(in.shear_directions, in.shear.size(), D, "shear_directions");
        modulus_measurements<D> m;
        m.young_directions = rows_of<D>(in.young_directions);
        m.young.assign(in.young.data(), in.young.data() + in.young.size());
        const auto normals = rows_of<D>(in.shear_normals);
        const auto along = rows_of<D>(in.shear_directions);
        for (std::size_t k = 0; k < normals.size(); ++k)
            m.shear_planes.push_back({normals[k], along[k]});
        m.shear.assign(in.shear.data(), in.shear.data() + in.shear.size());
        fit = fit_engineering_moduli<D>(m);
        w.text("kind", "moduli");
    }
    w.count("dimension", D);
    w.count("measured", fit.measured);
    w.count("unknowns", independent_constants<D>);
    w.matrix("C", fit.C);
    w.number("rms_residual", fit.rms_residual);
    w.count("rank", fit.rank);
    w.flag("determined", fit.determined);
    if (in.waves) {
        w.count("starts", fit.starts);
        w.count("best_start", fit.best_start);
        w.count("evaluations", fit.evaluations);
        w.count("alternatives", fit.alternatives);
        w.number("alternative_difference", fit.alternative_difference);
    } else {
        w.flag("invertible", fit.invertible);
    }
    if (fit.C.allFinite())
        append_fields(table, analyse<D, double>(fit.C, convention::paper));
}

} // namespace detail

/// The fit of `in` (o for the wave fit) as a field table: kind ("waves" or "moduli"),
/// dimension, measured, unknowns, C, rms_residual, rank, determined; waves: starts, best_start,
/// evaluations, alternatives, alternative_difference; moduli: invertible; then, where C is
/// finite, the report of C (tensor/report.hpp: A_G, A_C, ... in the paper's convention).
inline std::vector<field> elastic_fit_fields(const fit_input& in, const inversion_options& o) {
    o.check();
    std::vector<field> table;
    if (in.dim == 2)
        detail::fit_fields<2>(in, o, table);
    else if (in.dim == 3)
        detail::fit_fields<3>(in, o, table);
    else
        throw parameter_error("{dim} must be 2 or 3, got " + std::to_string(in.dim));
    return table;
}

/// The measurements of the JSON document of `granvox elastic-fit` read from `file`:
///   {"dimension": 3, "density": 1,
///    "waves": [{"n": [nx, ny, nz], "moduli": [P, S1, S2]}, {"n": [...], "speeds": [...]}, ...]}
/// or
///   {"young": [{"n": [...], "value": E}, ...], "shear": [{"n": [...], "m": [...], "value": G}]}
/// "dimension" is optional (the directions' length gives it); "density" (default 1) turns speeds
/// into moduli rho v^2; a null modulus or speed is not measured. Throws io::input_error naming
/// the file and the entry ("waves[2].n: ...") for a document that is not of this form.
inline fit_input read_fit_input(const nlohmann::json& j, const std::string& file) {
    auto fail = [&](const std::string& where, const std::string& message) -> void {
        throw io::input_error(file, where, message);
    };
    if (!j.is_object())
        fail("document", "must be a JSON object with \"waves\", or \"young\" and/or \"shear\"");
    for (const auto& [key, value] : j.items())
        if (key != "dimension" && key != "density" && key != "waves" && key != "young" &&
            key != "shear")
            fail(key, "is not a field (dimension, density, waves, young, shear)");
    fit_input in;
    in.waves = j.contains("waves");
    if (in.waves == (j.contains("young") || j.contains("shear")))
        fail("document", in.waves ? "gives waves and Young's or shear moduli: fit one kind"
                                  : "has no \"waves\", \"young\" or \"shear\"");
    in.dim = 0;
    if (j.contains("dimension")) {
        if (!j["dimension"].is_number_integer() ||
            (j["dimension"].get<long>() != 2 && j["dimension"].get<long>() != 3))
            fail("dimension", "must be 2 or 3");
        in.dim = j["dimension"].get<int>();
    }
    double density = 1;
    if (j.contains("density")) {
        if (!j["density"].is_number() || !(j["density"].get<double>() > 0) ||
            !std::isfinite(j["density"].get<double>()))
            fail("density", "must be a positive finite number");
        density = j["density"].get<double>();
    }
    // A vector of numbers of the document's dimension (nulls allowed where `nulls`).
    auto vector_of = [&](const nlohmann::json& v, const std::string& where, bool nulls) {
        if (!v.is_array() || v.empty())
            fail(where, "must be an array of numbers");
        if (in.dim == 0) {
            if (v.size() != 2 && v.size() != 3)
                fail(where, "must have 2 (2D) or 3 (3D) entries, got " + std::to_string(v.size()));
            in.dim = int(v.size());
        }
        if (int(v.size()) != in.dim)
            fail(where, "must have " + std::to_string(in.dim) + " entries (dimension " +
                            std::to_string(in.dim) + "), got " + std::to_string(v.size()));
        Eigen::VectorXd x(in.dim);
        for (int i = 0; i < in.dim; ++i) {
            if (v[std::size_t(i)].is_null() && nulls)
                x[i] = std::numeric_limits<double>::quiet_NaN();
            else if (v[std::size_t(i)].is_number())
                x[i] = v[std::size_t(i)].get<double>();
            else
                fail(where,
                     nulls ? "must hold numbers or null (not measured)" : "must hold numbers");
        }
        return x;
    };
    auto list_of = [&](const char* name) -> const nlohmann::json& {
        if (!j[name].is_array() || j[name].empty())
            fail(name, "must be a non-empty array of measurements");
        return j[name];
    };
    auto entry = [&](const nlohmann::json& e, const std::string& where,
                     std::initializer_list<const char*> keys) {
        if (!e.is_object())
            fail(where, "must be an object");
        for (const auto& item : e.items()) // (Clang 14 captures no structured binding)
            if (const std::string key = item.key();
                std::find_if(keys.begin(), keys.end(), [&](const char* k) { return key == k; }) ==
                keys.end())
                fail(where + "." + key, "is not a field here");
    };
    auto append = [](Eigen::MatrixXd& m, const Eigen::VectorXd& row) {
        m.conservativeResize(m.rows() + 1, row.size());
        m.row(m.rows() - 1) = row.transpose();
    };
    if (in.waves) {
        const auto& list = list_of("waves");
        for (std::size_t k = 0; k < list.size(); ++k) {
            const std::string where = "waves[" + std::to_string(k) + "]";
            const auto& e = list[k];
            entry(e, where, {"n", "moduli", "speeds"});
            if (!e.contains("n") || e.contains("moduli") == e.contains("speeds"))
                fail(where, "needs \"n\" and one of \"moduli\" or \"speeds\"");
            append(in.directions, vector_of(e["n"], where + ".n", false));
            if (e.contains("moduli")) {
                append(in.moduli, vector_of(e["moduli"], where + ".moduli", true));
            } else {
                const Eigen::VectorXd v = vector_of(e["speeds"], where + ".speeds", true);
                try {
                    append(in.moduli, wave_moduli_of_speeds(v, density));
                } catch (const std::invalid_argument& x) {
                    fail(where + ".speeds", x.what());
                }
            }
        }
        return in;
    }
    in.young.resize(0);
    in.shear.resize(0);
    auto value_of = [&](const nlohmann::json& e, const std::string& where) {
        if (!e.contains("value") || !e["value"].is_number())
            fail(where, "needs a number \"value\"");
        return e["value"].get<double>();
    };
    if (j.contains("young")) {
        const auto& list = list_of("young");
        for (std::size_t k = 0; k < list.size(); ++k) {
            const std::string where = "young[" + std::to_string(k) + "]";
            entry(list[k], where, {"n", "value"});
            if (!list[k].contains("n"))
                fail(where, "needs \"n\"");
            append(in.young_directions, vector_of(list[k]["n"], where + ".n", false));
            in.young.conservativeResize(in.young.size() + 1);
            in.young[in.young.size() - 1] = value_of(list[k], where);
        }
    }
    if (j.contains("shear")) {
        const auto& list = list_of("shear");
        for (std::size_t k = 0; k < list.size(); ++k) {
            const std::string where = "shear[" + std::to_string(k) + "]";
            entry(list[k], where, {"n", "m", "value"});
            if (!list[k].contains("n") || !list[k].contains("m"))
                fail(where, "needs \"n\" and \"m\"");
            append(in.shear_normals, vector_of(list[k]["n"], where + ".n", false));
            append(in.shear_directions, vector_of(list[k]["m"], where + ".m", false));
            in.shear.conservativeResize(in.shear.size() + 1);
            in.shear[in.shear.size() - 1] = value_of(list[k], where);
        }
    }
    in.young_directions.conservativeResize(in.young.size(), in.dim);
    in.shear_normals.conservativeResize(in.shear.size(), in.dim);
    in.shear_directions.conservativeResize(in.shear.size(), in.dim);
    return in;
}

} // namespace granvox::workflow
