/// @file module.hpp  What the parts of the Python module share: numpy arrays over Eigen storage
/// without copies, result tables (core/fields.hpp) and CLI reports (JSON) as Python objects, and
/// the guard every long call runs under (GIL released, Ctrl-C honoured).
///
/// The module is a second front end beside the CLI: it calls the same library workflows
/// (include/granvox/workflow/) with keyword arguments named as the CLI's options are
/// (--sweep-max: sweep_max), checked by the same library functions, so both accept the same
/// values and refuse the rest with the same message, each spelling the parameter its own way
/// (core/parameter_error.hpp). It includes no CLI header.
#pragma once

#include <Python.h>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include "granvox/core/fields.hpp"
#include "granvox/core/interrupt.hpp"
#include "granvox/workflow/minimizer_setup.hpp"

namespace granvox::python {

namespace py = pybind11;

/// The interrupt hook of a long call (core/interrupt.hpp): every 256 objective evaluations it
/// takes the GIL and runs Python's pending signal handlers; a handler that raises (Ctrl-C:
/// KeyboardInterrupt) cancels the computation with that exception.
inline void check_python_signals() {
    thread_local unsigned calls = 0;
    if (++calls % 256 != 0)
        return;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0)
        throw py::error_already_set();
}

/// Runs f() with the GIL released and check_python_signals as the interrupt hook; returns what f
/// returns. f must not touch Python objects.
template <class F>
decltype(auto) released(F&& f) {
    struct hook_guard {
        void (*saved)() = interrupt_hook;
        hook_guard() { interrupt_hook = &check_python_signals; }
        ~hook_guard() { interrupt_hook = saved; }
        hook_guard(const hook_guard&) = delete;
        hook_guard& operator=(const hook_guard&) = delete;
    };
    py::gil_scoped_release release;
    hook_guard hook;
    return f();
}

/// A numpy array of `shape` (C order) that owns `v`: moved to the heap and freed with the array.
template <class Vector>
py::array_t<typename Vector::Scalar> adopt(Vector&& v, std::vector<py::ssize_t> shape) {
    using S = typename Vector::Scalar;
    auto* owned = new Vector(std::forward<Vector>(v));
    py::capsule free_it(owned, [](void* p) { delete static_cast<Vector*>(p); });
    return py::array_t<S>(shape, owned->data(), free_it);
}

/// A row-major copy of a matrix as a numpy array (rows, cols).
template <class M>
py::array_t<double> matrix_array(const M& m) {
    using row_major = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    row_major r = m.template cast<double>();
    const auto rows = py::ssize_t(r.rows()), cols = py::ssize_t(r.cols());
    return adopt(std::move(r), {rows, cols});
}

/// One field's value as a Python object: bool, int, float, str, 2-D or 1-D array (float64; int64
/// for a list of counts), list of str.
inline py::object to_python(const field_value& value) {
    return std::visit(
        [](const auto& v) -> py::object {
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, Eigen::MatrixXd>)
                return matrix_array(v);
            else if constexpr (std::is_same_v<V, Eigen::VectorXd>) {
                const auto n = py::ssize_t(v.size());
                return adopt(Eigen::VectorXd(v), {n});
            } else if constexpr (std::is_same_v<V, std::vector<std::int64_t>>)
                return py::array_t<std::int64_t>(py::ssize_t(v.size()), v.data());
            else
                return py::cast(v);
        },
        value);
}

/// A result table as a dict, in table order: the fields of the CLI's JSON and HDF5 outputs of
/// the same result, under the same names (NaN where JSON writes null).
inline py::dict to_python(const std::vector<field>& table) {
    py::dict d;
    for (const field& f : table)
        d[py::str(f.name)] = to_python(f.value);
    return d;
}

/// A CLI JSON report as Python objects (objects as dicts, arrays as lists, null as None).
inline py::object to_python(const nlohmann::json& j) {
    switch (j.type()) {
    case nlohmann::json::value_t::object: {
        py::dict d;
        for (const auto& [k, v] : j.items())
            d[py::str(k)] = to_python(v);
        return d;
    }
    case nlohmann::json::value_t::array: {
        py::list l;
        for (const auto& v : j)
            l.append(to_python(v));
        return l;
    }
    case nlohmann::json::value_t::string:
        return py::str(j.get<std::string>());
    case nlohmann::json::value_t::boolean:
        return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
        return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
        return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
        return py::float_(j.get<double>());
    default:
        return py::none();
    }
}

void bind_tensors(py::module_& m);
void bind_packings(py::module_& m);
void bind_workflows(py::module_& m);

/// The minimiser keyword arguments (minimizer, tol, dt, max_iterations) as given, not yet checked
/// (a workflow's setup check finishes them in its own order, as the CLI's).
inline workflow::minimizer_options minimizer_fields(const std::string& name, double tol, double dt,
                                                    long max_iterations) {
    workflow::minimizer_options m;
    m.name = name;
    m.choice.force_tol = tol;
    m.choice.dt0 = dt;
    m.choice.max_iterations = max_iterations;
    return m;
}
/// The same, checked by the library's finish_minimizer_options.
inline workflow::minimizer_options minimizer_of(const std::string& name, double tol, double dt,
                                                long max_iterations) {
    workflow::minimizer_options m = minimizer_fields(name, tol, dt, max_iterations);
    workflow::finish_minimizer_options(m);
    return m;
}

} // namespace granvox::python
