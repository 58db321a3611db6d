/// @file stored_model.hpp  The models a file can hold and the one dispatch that reads them: a
/// group of an HDF5 file becomes the scene and state of its model, every check in the library
/// with a message naming the file and the group. The CLI's commands that read a stored model
/// (moduli, rearrangements) and the Python module call it.
///
///   io::with_stored_model("net.h5", "", 0, [](auto& scene, const Eigen::VectorXd& x,
///                                             const auto& record, const std::string& group) {
///       return elastic::linear_response(scene, x).C_energy(0, 0);
///   });
///
/// The models are those of the one registry, model::models (model/registry.hpp): a group's
/// attribute `model` names the record it holds (a group without one is a packing), and
/// `stored_reader<M>` reads the record of model M, the first model stored as it: its
/// `with_scene<D>(h5, file, group, f)` reads the record from the open file, closes it and calls f.
/// A packing's reader then builds the scene of the boundary its record names. A new packing
/// boundary needs nothing here; a model with a record of its own, one reader.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/parameter_error.hpp"
#include "granvox/io/error.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/io/network.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/io/scene_record.hpp"
#include "granvox/model/registry.hpp"
#include "granvox/potential/names.hpp"
#include "granvox/scene/periodic_scene.hpp"
#include "granvox/scene/walled_scene.hpp"

namespace granvox::io {

/// The scene of type Scene (a packing boundary's, model/packing_boundaries.hpp) that record
/// `rec` describes, its free vertices set free in x (the grains' state, extended).
template <class Scene>
Scene scene_of_record(const packing_record<Scene::dim, double>& rec, const std::string& file,
                      const std::string& where, Eigen::VectorXd& x) {
    constexpr int D = Scene::dim;
    if constexpr (!Scene::has_vertices) {
        if (!(rec.cell.determinant() > 0))
            throw input_error(file, where + ": cell with det <= 0");
        return Scene(periodic<D, double>(rec.cell), rec.radius);
    } else {
        using walls_type = typename Scene::boundary_type;
        const bool any_free =
            std::find_if(rec.free_vertices.begin(), rec.free_vertices.end(),
                         [](auto v) { return v != 0; }) != rec.free_vertices.end();
        if constexpr (!walls_type::flexible) {
            if (any_free)
                throw input_error(file, where + ": fixed walls with free vertices");
            return Scene(walls_of<walls_type>(rec, file), rec.radius);
        } else {
            Scene s(walls_of<walls_type>(rec, file), rec.radius);
            rest_shape(s) = rest_shape_of(rec, s.boundary(), file);
            if (any_free) {
                std::vector<bool> mask;
                for (const auto v : rec.free_vertices)
                    mask.push_back(v != 0);
                x = s.set_free(x, mask);
            }
            return s;
        }
    }
}

/// The reader of model M's record (specialised below for each record).
template <class M>
struct stored_reader;

/// Grains in a periodic cell or in walls (the registry's packing boundaries, each with the
/// potentials it is built for): io/packing.hpp's record.
template <class Model>
requires model::is_packing_boundary<Model>
struct stored_reader<Model> {

    /// Calls f(scene, x, record, group) with the scene and state of the packing record `rec`.
    template <int D, class F>
    static auto with_record(const std::string& file, const packing_record<D, double>& rec,
                            const std::string& group, F&& f) {
        const std::string where = "packing '" + group + "'";
        if (!rec.positions.allFinite() || !rec.radius.allFinite())
            throw input_error(file, where + ": non-finite grain position or radius");
        if (!names_potential(rec.potential))
            throw input_error(file, where + ": unknown potential '" + rec.potential +
                                        "' (expected " + potential_choices() + ")");
        if (!model::packing_boundary_names.find(rec.boundary))
            throw input_error(file, where + ": unknown boundary '" + rec.boundary + "' (expected " +
                                        model::packing_boundary_names.expected() + ")");
        if (!model::boundary_takes(rec.boundary, rec.potential))
            throw input_error(file, where + ": boundary " + rec.boundary + " is built for the " +
                                        model::boundary_potentials(rec.boundary) +
                                        " potential only");
        Eigen::VectorXd x = grain_state(rec);
        return model::with_packing_boundary(rec.boundary, [&]<class M>() {
            return with_named_potential<typename M::potentials>(rec.potential, [&]<class P>() {
                auto s = scene_of_record<typename M::template scene<D, P>>(rec, file, where, x);
                return f(s, x, rec, group);
            });
        });
    }

    /// Reads the packing in `group` of h (closing the file before f runs) and calls f.
    template <int D, class F>
    static auto with_scene(h5_file& h, const std::string& file, const std::string& group, F&& f) {
        auto rec = read_packing<D, double>(h, group);
        h.close();
        return with_record<D>(file, rec, group, f);
    }
};

/// A periodic spring network (model/spring_network.hpp, io/network.hpp).
template <>
struct stored_reader<model::spring_network_model> {
    template <int D, class F>
    static auto with_scene(h5_file& h, const std::string& file, const std::string& group, F&& f) {
        const network_record<D> rec = read_network<D>(h, group);
        h.close();
        auto s = [&] {
            try {
                return rec.network.scene();
            } catch (const std::invalid_argument& e) {
                throw input_error(file, "network '" + group + "': " + e.what());
            }
        }();
        const Eigen::VectorXd x = rec.network.state();
        return f(s, x, rec, group);
    }
};

/// The record a file holds a model as (its group's attribute `model`), of a record read.
template <int D>
std::string model_name(const packing_record<D, double>&) {
    return std::string(model::packing_record_name);
}
template <int D>
std::string model_name(const network_record<D>&) {
    return std::string(model::spring_network_model::record);
}

/// The records a file can hold, "packing, spring_network".
inline std::string stored_model_names() {
    std::string out;
    model::for_each_record(
        [&]<class M>() { out += (out.empty() ? "" : ", ") + std::string(M::record); });
    return out;
}

/// The group to read: `path` if given, else the first default group of a model that the file
/// has ("packing", then "network"); a sweep file needs a path.
inline std::string stored_group(const h5_file& f, const std::string& file,
                                const std::string& path) {
    if (!path.empty()) {
        if (!f.is_group(path))
            throw input_error(file, "no packing group '" + path + "'");
        return path;
    }
    std::string found;
    model::for_each_record([&]<class M>() {
        if (found.empty() && f.is_group(std::string(M::default_group)))
            found = std::string(M::default_group);
    });
    if (!found.empty())
        return found;
    if (f.is_group("sweep")) {
        const auto names = f.open_group("sweep").member_names();
        throw input_error(file, "no group 'packing' but a sweep of " +
                                    std::to_string(names.size()) +
                                    " packings: choose one with {group} sweep/" +
                                    (names.empty() ? std::string("00") : names.front()));
    }
    throw input_error(file, "no packing in this file (no group 'packing'; written by "
                            "granvox jam or granvox sweep?)");
}

/// The dimension of the model at `group`, 2 or 3, and `expected` unless 0.
inline int stored_dimension(const h5_file& f, const std::string& file, const std::string& group,
                            int expected) {
    std::int64_t dim = 0;
    {
        const h5_group g = f.open_group(group);
        if (!g.is_dataset("positions"))
            throw input_error(file, "group '" + group +
                                        "' is not a packing or network (no dataset 'positions')");
        dim = g.attribute_int64("dimension");
    }
    if (dim != 2 && dim != 3)
        throw input_error(file, "packing '" + group + "' has dimension " + std::to_string(dim) +
                                    " (expected 2 or 3)");
    if (expected != 0 && dim != expected)
        throw input_error(file, "packing '" + group + "' has dimension " + std::to_string(dim) +
                                    ", but {dim} " + std::to_string(expected) + " was asked for");
    return int(dim);
}

/// The model stored at `group` (its attribute `model`; "packing" without one).
inline std::string stored_model_name(const h5_file& f, const std::string& file,
                                     const std::string& group) {
    const h5_group g = f.open_group(group);
    if (!g.has_attribute("model"))
        return std::string(model::packing_record_name);
    std::string name = g.attribute_string("model");
    bool known = false;
    model::for_each_record([&]<class M>() { known = known || name == M::record; });
    if (!known)
        throw input_error(file, "group '" + group + "' holds the model '" + name +
                                    "', which this granvox does not know (it reads " +
                                    stored_model_names() + ")");
    return name;
}

namespace detail {
/// stored_reader<M>::with_scene<D> of the model M of record_models (from index I on) stored as
/// `record`.
template <int D, std::size_t I, class F>
auto with_record(std::string_view record, h5_file& h, const std::string& file,
                 const std::string& group, F& f) {
    using M = std::tuple_element_t<I, model::record_models>;
    if constexpr (I + 1 == std::tuple_size_v<model::record_models>)
        return stored_reader<M>::template with_scene<D>(h, file, group, f); // the name was checked
    else {
        if (record == M::record)
            return stored_reader<M>::template with_scene<D>(h, file, group, f);
        return with_record<D, I + 1>(record, h, file, group, f);
    }
}
} // namespace detail

/// The rule of every command that measures a stored state: refuse one off force balance unless
/// the caller's tolerance accepts it. Throws input_error naming the file, the group, the largest
/// force and the tolerance when max |dU/dx| of scene s at x exceeds `tol` (or is not finite);
/// `why` says what needs the balance and how to accept the state. Returns max |dU/dx|.
template <class Scene>
double require_force_balance(Scene& s, const Eigen::VectorXd& x, double tol,
                             const std::string& file, const std::string& group,
                             const std::string& why) {
    Eigen::VectorXd g(x.size());
    s.energy_gradient(x, g);
    const double max_force = g.size() > 0 ? g.template lpNorm<Eigen::Infinity>() : 0.0;
    if (!(max_force <= tol)) {
        char text[96];
        std::snprintf(text, sizeof text,
                      " is not at force balance (max |dU/dx| = %.3e > %.1e): ", max_force, tol);
        throw input_error(file, "packing '" + group + "'" + text + why);
    }
    return max_force;
}

/// Checks the dimension a caller expects of a stored model: 0 (the file's), 2 or 3.
inline void check_expected_dimension(int dim) {
    if (dim != 0 && dim != 2 && dim != 3)
        throw parameter_error("{dim} must be 2 or 3, got " + std::to_string(dim));
}

/// Opens `file`, finds its group (stored_group of `path`), checks its dimension (`expected`, 0
/// for either) and model, reads it and closes the file (so that f may rewrite it), then calls
/// f(scene, x, record, group) with the model's scene, state and record (packing_record or
/// network_record: both name their `potential` and `boundary`) and returns what f returns, which
/// must be one type for every model.
template <class F>
auto with_stored_model(const std::string& file, const std::string& path, int expected, F&& f) {
    check_expected_dimension(expected);
    h5_file h(file, file_mode::read_only);
    const std::string group = stored_group(h, file, path);
    const int dim = stored_dimension(h, file, group, expected);
    const std::string model = stored_model_name(h, file, group);
    if (dim == 2)
        return detail::with_record<2, 0>(model, h, file, group, f);
    return detail::with_record<3, 0>(model, h, file, group, f);
}

} // namespace granvox::io
