/// @file module.cpp  `import granvox`: the module, its exceptions, and the elastic-tensor part
/// (anisotropy of stacks of tensors, the crystal database, random tensors).
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "module.hpp"

#include "granvox/io/atomic_write.hpp"
#include "granvox/io/crystal_db.hpp"
#include "granvox/tensor/report.hpp"
#include "granvox/version.hpp"
#include "granvox/workflow/elastic_analysis.hpp"
#include "granvox/workflow/elastic_fit.hpp"
#include "granvox/workflow/random_tensors.hpp"

namespace granvox::python {

namespace {

/// The shape of an array as "(a, b, c)".
std::string shape_text(const py::array& a) {
    std::ostringstream s;
    s << '(';
    for (py::ssize_t k = 0; k < a.ndim(); ++k)
        s << (k ? ", " : "") << a.shape(k);
    s << (a.ndim() == 1 ? ",)" : ")");
    return s.str();
}

/// Writes the fields of one tensor report (tensor/report.hpp, visit_fields) into entry i of one
/// array per field, in the order visit_fields gives them.
struct stack_writer {
    std::vector<void*> columns;
    py::ssize_t i = 0;
    std::size_t next = 0;

    template <class T>
    void number(const char*, T v) {
        static_cast<double*>(columns[next++])[i] = double(v);
    }
    void flag(const char*, bool v) { static_cast<bool*>(columns[next++])[i] = v; }
};

/// The names and kinds (flag or number) of the report's fields, in visit_fields order.
struct field_names {
    std::vector<std::string> names;
    std::vector<bool> is_flag;
    template <class T>
    void number(const char* n, T) {
        names.emplace_back(n);
        is_flag.push_back(false);
    }
    void flag(const char* n, bool) {
        names.emplace_back(n);
        is_flag.push_back(true);
    }
};

template <int D>
void analyse_stack(const double* C, py::ssize_t count, convention conv, stack_writer& w) {
    constexpr int V = voigt_size<D>;
    for (py::ssize_t k = 0; k < count; ++k) {
        const voigt_matrix<D, double> c =
            Eigen::Map<const Eigen::Matrix<double, V, V, Eigen::RowMajor>>(C + k * V * V);
        w.i = k;
        w.next = 0;
        visit_fields(analyse<D, double>(c, conv), w);
    }
}

py::dict anisotropy_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& C,
                       const std::string& convention_name) {
    const convention conv = convention_names.parse_option("convention", convention_name);
    const py::ssize_t nd = C.ndim();
    const py::ssize_t V = nd >= 2 ? C.shape(nd - 1) : 0;
    if (nd < 2 || C.shape(nd - 2) != V || (V != 3 && V != 6))
        throw py::value_error("C must have shape (..., 3, 3) (2D) or (..., 6, 6) (3D), got " +
                              shape_text(C));
    std::vector<py::ssize_t> lead(C.shape(), C.shape() + nd - 2);
    py::ssize_t count = 1;
    for (const auto s : lead)
        count *= s;
    field_names names;
    visit_fields(tensor_report<double>{}, names);
    py::dict out;
    stack_writer w;
    for (std::size_t f = 0; f < names.names.size(); ++f) {
        py::array a = names.is_flag[f] ? py::array(py::array_t<bool>(lead))
                                       : py::array(py::array_t<double>(lead));
        w.columns.push_back(a.mutable_data());
        out[py::str(names.names[f])] = a;
    }
    const double* data = C.data();
    released([&] {
        if (V == 3)
            analyse_stack<2>(data, count, conv, w);
        else
            analyse_stack<3>(data, count, conv, w);
    });
    if (lead.empty()) // one tensor: numpy scalars, as numpy's reductions give
        for (auto item : out)
            out[item.first] = item.second[py::tuple()];
    return out;
}

py::dict read_crystals(const std::string& path) {
    const auto records = released([&] { return io::read_crystal_db(path); });
    const auto n = py::ssize_t(records.size());
    py::array_t<double> C({n, py::ssize_t(6), py::ssize_t(6)}),
        S({n, py::ssize_t(6), py::ssize_t(6)});
    py::array_t<std::int64_t> group(n);
    py::array_t<double> au(n), kv(n), kr(n), gv(n), gr(n);
    py::list ids, formulas, systems;
    auto c = C.mutable_unchecked<3>();
    auto s = S.mutable_unchecked<3>();
    for (py::ssize_t k = 0; k < n; ++k) {
        const auto& r = records[std::size_t(k)];
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) {
                c(k, i, j) = r.elastic_tensor(i, j);
                s(k, i, j) = r.compliance_tensor(i, j);
            }
        group.mutable_at(k) = r.space_group;
        au.mutable_at(k) = r.elastic_anisotropy;
        kv.mutable_at(k) = r.k_voigt;
        kr.mutable_at(k) = r.k_reuss;
        gv.mutable_at(k) = r.g_voigt;
        gr.mutable_at(k) = r.g_reuss;
        ids.append(r.material_id);
        formulas.append(r.formula);
        systems.append(std::string(io::to_string(r.system())));
    }
    py::dict d;
    d["material_id"] = ids;
    d["formula"] = formulas;
    d["space_group"] = group;
    d["crystal_system"] = systems;
    d["elastic_tensor"] = C;
    d["compliance_tensor"] = S;
    d["elastic_anisotropy"] = au;
    d["K_Voigt"] = kv;
    d["K_Reuss"] = kr;
    d["G_Voigt"] = gv;
    d["G_Reuss"] = gr;
    return d;
}

py::dict random_tensors(int dim, long per_delta, int deltas, double delta_min, double delta_max,
                        std::uint64_t seed, const std::string& convention_name,
                        const std::string& out, bool force) {
    workflow::random_options o;
    o.dim = dim;
    o.per_delta = per_delta;
    o.n_delta = deltas;
    o.dmin = delta_min;
    o.dmax = delta_max;
    o.seed = seed;
    o.conv_name = convention_name;
    o.out = out;
    o.force = force;
    workflow::check_random_options(o);
    auto s = released([&] {
        auto sample = workflow::draw_random_tensors(o);
        if (!out.empty())
            io::write_h5_atomically(
                out, "random-tensors",
                [&](io::h5_file& f) { workflow::write_random_tensors(f, o, sample); },
                io::writer::this_one); // an interpreter may run other threads
        return sample;
    });
    const py::ssize_t K = py::ssize_t(s.delta.size()), M = py::ssize_t(per_delta);
    py::array_t<bool> stable({K, M});
    for (py::ssize_t k = 0; k < K * M; ++k)
        stable.mutable_data()[k] = s.stable[std::size_t(k)] != 0;
    py::dict d;
    d["delta"] = py::array_t<double>(K, s.delta.data());
    d["A_G"] = py::array_t<double>({K, M}, s.A_G.data());
    d["A_C"] = py::array_t<double>({K, M}, s.A_C.data());
    d["min_eigenvalue"] = py::array_t<double>({K, M}, s.min_eig.data());
    d["stable"] = stable;
    d["seconds_generate"] = s.t_generate;
    d["seconds_analyse"] = s.t_analyse;
    return d;
}

template <int D>
py::tuple draw_tensors(double delta, long count, std::uint64_t seed) {
    constexpr int V = voigt_size<D>;
    py::array_t<double> C({py::ssize_t(count), py::ssize_t(V), py::ssize_t(V)});
    py::array_t<double> eig(count);
    py::array_t<bool> stable(count);
    double* c = C.mutable_data();
    double* e = eig.mutable_data();
    bool* st = stable.mutable_data();
    released([&] {
        std::mt19937_64 rng(seed);
        for (long k = 0; k < count; ++k) {
            const auto r = random_elastic_tensor<D, double>(delta, rng);
            Eigen::Map<Eigen::Matrix<double, V, V, Eigen::RowMajor>>(c + k * V * V) = r.C;
            e[k] = r.min_eigenvalue;
            st[k] = r.stable;
        }
    });
    return py::make_tuple(C, eig, stable);
}

py::tuple random_elastic_tensors(int dim, double delta, long count, std::uint64_t seed) {
    if (dim != 2 && dim != 3)
        throw parameter_error("{dim} must be 2 or 3, got " + std::to_string(dim));
    if (!(delta >= 0) || !std::isfinite(delta))
        throw py::value_error("delta must be a finite number >= 0");
    if (count < 0)
        throw py::value_error("count must be >= 0");
    return dim == 2 ? draw_tensors<2>(delta, count, seed) : draw_tensors<3>(delta, count, seed);
}

/// The leading shape of a stack of Voigt matrices (..., V, V) and V; ValueError otherwise.
std::pair<std::vector<py::ssize_t>, py::ssize_t> stack_shape(const py::array& C) {
    const py::ssize_t nd = C.ndim();
    const py::ssize_t V = nd >= 2 ? C.shape(nd - 1) : 0;
    if (nd < 2 || C.shape(nd - 2) != V || (V != 3 && V != 6))
        throw py::value_error("C must have shape (..., 3, 3) (2D) or (..., 6, 6) (3D), got " +
                              shape_text(C));
    return {std::vector<py::ssize_t>(C.shape(), C.shape() + nd - 2), V};
}

using c_array = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::object elastic_analysis_py(const c_array& C, double density, double symmetry_tolerance) {
    const auto [lead, V] = stack_shape(C);
    elastic_analysis_options o;
    o.density = density;
    o.symmetry_tolerance = symmetry_tolerance;
    o.check();
    if (lead.size() > 1)
        throw py::value_error("elastic_analysis takes one tensor (V, V) or a list (k, V, V), got " +
                              shape_text(C));
    const std::size_t count = lead.empty() ? 1 : std::size_t(lead.front());
    const double* data = C.data();
    const py::ssize_t size = V; // a structured binding is not captured by lambdas in C++20
    const bool one = lead.empty();
    const auto tables = released([&] {
        std::vector<std::vector<field>> out;
        for (std::size_t k = 0; k < count; ++k) {
            const Eigen::Map<
                const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
                c(data + k * std::size_t(size * size), size, size);
            try {
                out.push_back(workflow::elastic_analysis_fields(c, o));
            } catch (const parameter_error&) {
                throw;
            } catch (const std::invalid_argument& e) { // which tensor, as the CLI names the line
                if (one)
                    throw;
                throw std::invalid_argument("C[" + std::to_string(k) + "]: " + e.what());
            }
        }
        return out;
    });
    if (one)
        return to_python(tables.front());
    py::list out;
    for (const auto& t : tables)
        out.append(to_python(t));
    return out;
}

/// Unit directions of shape (k, D) (or one (D,)) for tensors of dimension D; ValueError otherwise.
std::vector<Eigen::VectorXd> directions_of(const c_array& n, int D, const char* name) {
    const bool one = n.ndim() == 1;
    if (!((one && n.shape(0) == D) || (n.ndim() == 2 && n.shape(1) == D)))
        throw py::value_error(std::string(name) + " must have shape (k, " + std::to_string(D) +
                              ") or (" + std::to_string(D) + ",) for a " + std::to_string(D) +
                              "D tensor, got " + shape_text(n));
    const py::ssize_t k = one ? 1 : n.shape(0);
    std::vector<Eigen::VectorXd> out;
    for (py::ssize_t i = 0; i < k; ++i) {
        Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(n.data() + i * D, D);
        if (!(v.norm() > 0) || !v.allFinite())
            throw py::value_error(std::string(name) + " holds a zero or non-finite direction");
        out.push_back(v.normalized());
    }
    return out;
}

/// d[name] = a, or its first entry where the caller gave one direction rather than a list.
void put_first_or_all(py::dict& d, const char* name, const py::array_t<double>& a, bool one) {
    d[name] = one ? py::object(a[py::int_(0)]) : py::object(a);
}

template <int D>
py::dict directional_py(const voigt_matrix<D, double>& C, const std::vector<Eigen::VectorXd>& n,
                        const std::vector<Eigen::VectorXd>* m, bool one) {
    const voigt_matrix<D, double> S = directional_compliance<D>(C);
    const py::ssize_t k = py::ssize_t(n.size());
    py::array_t<double> E(k), beta(k), M(k), G(k), nu(k);
    for (py::ssize_t i = 0; i < k; ++i) {
        const vec<D, double> ni = n[std::size_t(i)];
        E.mutable_at(i) = young_modulus<D>(S, ni);
        beta.mutable_at(i) = linear_compressibility<D>(S, ni);
        M.mutable_at(i) = longitudinal_modulus<D>(C, ni);
        if (D == 2 || m) {
            vec<D, double> mi = perpendicular<D>(ni);
            if (m) {
                mi = (*m)[std::size_t(i)];
                if (std::abs(mi.dot(ni)) > 1e-8)
                    throw py::value_error("m[" + std::to_string(i) +
                                          "] is not perpendicular to n (|n.m| > 1e-8)");
            }
            G.mutable_at(i) = shear_modulus<D>(S, ni, mi);
            nu.mutable_at(i) = poisson_ratio<D>(S, ni, mi);
        }
    }
    py::dict d;
    auto put = [&](const char* name, py::array_t<double>& a) { put_first_or_all(d, name, a, one); };
    put("E", E);
    put("beta", beta);
    put("M", M);
    if (D == 2 || m) {
        put("G", G);
        put("nu", nu);
    }
    return d;
}

py::dict directional_moduli_py(const c_array& C, const c_array& n, const py::object& m_in) {
    const auto [lead, V] = stack_shape(C);
    if (!lead.empty())
        throw py::value_error("directional_moduli takes one tensor, shape (3, 3) or (6, 6), got " +
                              shape_text(C));
    const int D = V == 3 ? 2 : 3;
    const auto dirs = directions_of(n, D, "n");
    std::vector<Eigen::VectorXd> ms;
    if (!m_in.is_none()) {
        ms = directions_of(m_in.cast<c_array>(), D, "m");
        if (ms.size() != dirs.size())
            throw py::value_error("m must have as many directions as n");
    }
    const auto* m = m_in.is_none() ? nullptr : &ms;
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        c(C.data(), V, V);
    const Eigen::MatrixXd sym = (c + c.transpose()) / 2;
    if (D == 2)
        return directional_py<2>(voigt_matrix<2, double>(sym), dirs, m, n.ndim() == 1);
    return directional_py<3>(voigt_matrix<3, double>(sym), dirs, m, n.ndim() == 1);
}

template <int D>
py::dict wave_modes_of(const voigt_matrix<D, double>& C, const std::vector<Eigen::VectorXd>& n,
                       double density, bool one) {
    const py::ssize_t k = py::ssize_t(n.size());
    py::array_t<double> speed({k, py::ssize_t(D)}), modulus({k, py::ssize_t(D)}),
        pol({k, py::ssize_t(D), py::ssize_t(D)}), group({k, py::ssize_t(D), py::ssize_t(D)});
    auto s = speed.mutable_unchecked<2>();
    auto mo = modulus.mutable_unchecked<2>();
    auto p = pol.mutable_unchecked<3>();
    auto g = group.mutable_unchecked<3>();
    for (py::ssize_t i = 0; i < k; ++i) {
        const auto modes = wave_modes<D>(C, vec<D, double>(n[std::size_t(i)]), density);
        for (int j = 0; j < D; ++j) {
            const auto& w = modes[std::size_t(j)];
            s(i, j) = w.speed;
            mo(i, j) = w.modulus;
            for (int c = 0; c < D; ++c) {
                p(i, j, c) = w.polarisation[c];
                g(i, j, c) = w.group_velocity[c];
            }
        }
    }
    py::dict d;
    auto put = [&](const char* name, py::array_t<double>& a) { put_first_or_all(d, name, a, one); };
    put("speed", speed);
    put("modulus", modulus);
    put("polarisation", pol);
    put("group_velocity", group);
    return d;
}

py::dict wave_modes_py(const c_array& C, const c_array& n, double density) {
    const auto [lead, V] = stack_shape(C);
    if (!lead.empty())
        throw py::value_error("wave_modes takes one tensor, shape (3, 3) or (6, 6), got " +
                              shape_text(C));
    require_positive("density", density); // before any direction (wave_modes checks it too)
    const int D = V == 3 ? 2 : 3;
    const auto dirs = directions_of(n, D, "n");
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        c(C.data(), V, V);
    if (D == 2)
        return wave_modes_of<2>(voigt_matrix<2, double>(c), dirs, density, n.ndim() == 1);
    return wave_modes_of<3>(voigt_matrix<3, double>(c), dirs, density, n.ndim() == 1);
}

py::dict crystal_symmetry_py(const std::string& path, double symmetry_tolerance) {
    elastic_analysis_options o;
    o.symmetry_tolerance = symmetry_tolerance;
    o.check();
    return to_python(
        released([&] { return workflow::crystal_symmetry_fields(io::read_crystal_db(path), o); }));
}

/// A (k, cols) array as a matrix (cols = -1: any); ValueError naming it otherwise.
Eigen::MatrixXd rows_of(const c_array& a, const char* name, py::ssize_t cols) {
    if (a.ndim() != 2 || (cols >= 0 && a.shape(1) != cols))
        throw py::value_error(std::string(name) + " must have shape (k, " +
                              (cols >= 0 ? std::to_string(cols) : std::string("D")) + "), got " +
                              shape_text(a));
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        a.data(), a.shape(0), a.shape(1));
}

Eigen::VectorXd values_of(const c_array& a, const char* name) {
    if (a.ndim() != 1)
        throw py::value_error(std::string(name) + " must have shape (k,), got " + shape_text(a));
    return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

py::dict fit_wave_moduli_py(const c_array& n, const std::optional<c_array>& moduli,
                            const std::optional<c_array>& speeds, double density, int starts,
                            double perturbation, std::uint64_t seed, int max_evaluations) {
    if (moduli.has_value() == speeds.has_value())
        throw py::value_error("give one of moduli or speeds");
    workflow::fit_input in;
    in.directions = rows_of(n, "n", -1);
    in.dim = int(in.directions.cols());
    if (in.dim != 2 && in.dim != 3)
        throw py::value_error("n must have shape (k, 2) or (k, 3), got " + shape_text(n));
    in.moduli = moduli
                    ? rows_of(*moduli, "moduli", in.dim)
                    : workflow::wave_moduli_of_speeds(rows_of(*speeds, "speeds", in.dim), density);
    inversion_options o;
    o.starts = starts;
    o.perturbation = perturbation;
    o.seed = seed;
    o.max_evaluations = max_evaluations;
    return to_python(released([&] { return workflow::elastic_fit_fields(in, o); }));
}

py::dict fit_engineering_moduli_py(const std::optional<c_array>& young_n,
                                   const std::optional<c_array>& young,
                                   const std::optional<c_array>& shear_n,
                                   const std::optional<c_array>& shear_m,
                                   const std::optional<c_array>& shear) {
    if (young_n.has_value() != young.has_value() || shear_n.has_value() != shear.has_value() ||
        shear_n.has_value() != shear_m.has_value())
        throw py::value_error("give young_directions with young, and shear_normals and "
                              "shear_directions with shear");
    if (!young && !shear)
        throw py::value_error("give young_directions and young, or shear_normals, "
                              "shear_directions and shear");
    workflow::fit_input in;
    in.waves = false;
    in.dim = int(young_n ? rows_of(*young_n, "young_directions", -1).cols()
                         : rows_of(*shear_n, "shear_normals", -1).cols());
    if (in.dim != 2 && in.dim != 3)
        throw py::value_error("directions must have 2 or 3 columns, got " + std::to_string(in.dim));
    const Eigen::MatrixXd none(0, in.dim);
    in.young_directions = young_n ? rows_of(*young_n, "young_directions", in.dim) : none;
    in.young = young ? values_of(*young, "young") : Eigen::VectorXd(0);
    in.shear_normals = shear_n ? rows_of(*shear_n, "shear_normals", in.dim) : none;
    in.shear_directions = shear_m ? rows_of(*shear_m, "shear_directions", in.dim) : none;
    in.shear = shear ? values_of(*shear, "shear") : Eigen::VectorXd(0);
    return to_python(released([&] { return workflow::elastic_fit_fields(in, {}); }));
}

} // namespace

void bind_tensors(py::module_& m) {
    const elastic_analysis_options defaults;
    m.def("elastic_analysis", &elastic_analysis_py, py::arg("C"),
          py::arg("density") = defaults.density,
          py::arg("symmetry_tolerance") = defaults.symmetry_tolerance,
          R"doc(What an elastic tensor means in the lab: `granvox elastic-analysis` on one tensor
(V, V) or a list of them (k, V, V); V = 3 (2D) or 6 (3D), Voigt order, engineering shear strains;
the symmetric part is analysed.

Returns a dict (a list of dicts for a list) with the fields of the CLI's JSON, in its order:
positive_definite; E, beta, G, nu as _min, _max (E and G also _ratio) with their directions
_min_n, _max_n (G, nu also _min_m, _max_m); K_Hill, G_Hill, E_Hill, nu_Hill; density,
waves_propagate and per wave mode X (P, S1, S2; 2D P, S) v_X_min, v_X_max, their directions
and the wave moduli M_X_min, M_X_max (rho v^2); symmetry_class, symmetry_tolerance and per
class c distance_c, axes_c, closest_c. docs/ANISOTROPY.md defines each. A singular tensor
raises ValueError.)doc");
    m.def("directional_moduli", &directional_moduli_py, py::arg("C"), py::arg("n"),
          py::arg("m") = py::none(),
          R"doc(Directional moduli of one tensor C (V, V) along unit directions n, shape (k, D) or
(D,) (normalised here): E (Young's modulus), beta (linear compressibility), M (longitudinal
modulus C_ijkl n_i n_j n_k n_l) and, in 2D or with m given (perpendicular to n, same shape), G
(shear modulus in the plane of n and m) and nu (Poisson's ratio, lateral strain along m).
Arrays of shape (k,), or floats for one direction.)doc");
    m.def("wave_modes", &wave_modes_py, py::arg("C"), py::arg("n"),
          py::arg("density") = defaults.density,
          R"doc(Plane waves along unit directions n (k, D) or (D,) in a medium of moduli C and
mass density `density`: the D modes, fastest first (P, S1, S2; 2D P, S), as speed (k, D; NaN
where the wave modulus is <= 0), modulus (k, D; rho v^2, the eigenvalues of the Christoffel
matrix), polarisation (k, D, D; [direction, mode, component]) and group_velocity (k, D, D).)doc");
    const inversion_options fit;
    m.def("fit_wave_moduli", &fit_wave_moduli_py, py::arg("n"), py::arg("moduli") = py::none(),
          py::arg("speeds") = py::none(), py::arg("density") = 1.0, py::arg("starts") = fit.starts,
          py::arg("perturbation") = fit.perturbation, py::arg("seed") = fit.seed,
          py::arg("max_evaluations") = fit.max_evaluations,
          R"doc(`granvox elastic-fit` on wave data: the tensor C whose Christoffel eigenvalues
along the directions n (k, D) best match the measured wave moduli rho v^2 (k, D; fastest first,
NaN where not measured), or the speeds (k, D) at mass density `density`. Least squares on the
relative residuals from a linear estimate, the isotropic tensor and starts - 2 perturbed starts
(docs/ANISOTROPY.md, "From measurements back to C").

Returns the dict of the CLI's JSON: kind, dimension, measured, unknowns, C, rms_residual, rank,
determined (the data fix C locally), starts, best_start, evaluations, alternatives (starts that
end at another tensor fitting as well) and alternative_difference, then the anisotropy report of
C (A_G, A_C, ... as granvox.anisotropy). ValueError for bad data or options.)doc");
    m.def("fit_engineering_moduli", &fit_engineering_moduli_py,
          py::arg("young_directions") = py::none(), py::arg("young") = py::none(),
          py::arg("shear_normals") = py::none(), py::arg("shear_directions") = py::none(),
          py::arg("shear") = py::none(),
          R"doc(`granvox elastic-fit` on Young's and shear moduli: the tensor C whose E(n) along
young_directions (k, D) and G(n, m) for the planes shear_normals, shear_directions (k', D; m
perpendicular to n) best match the values young (k,) and shear (k',): one linear least-squares
fit of the compliance S = C^-1 (docs/ANISOTROPY.md, "From measurements back to C").

Returns the dict of the CLI's JSON: kind, dimension, measured, unknowns, C (NaN if the fitted
compliance is singular), rms_residual, rank, determined, invertible, then the anisotropy report of
C where it is finite. ValueError for bad data.)doc");
    m.def("crystal_symmetry", &crystal_symmetry_py, py::arg("path"),
          py::arg("symmetry_tolerance") = defaults.symmetry_tolerance,
          R"doc(`granvox elastic-analysis --crystals PATH`: the symmetry class found for each
crystal of the database (the most symmetric class within symmetry_tolerance) against its
declared crystal system. Returns a dict: tensors, recovered, more_symmetric, less_symmetric,
other, declared, found, confusion (declared x found counts), misses, seconds_per_tensor.)doc");
    m.def("anisotropy", &anisotropy_of, py::arg("C"), py::arg("convention") = "paper",
          R"doc(Anisotropy measures of one elastic tensor or a stack of them.

C: array of shape (..., 3, 3) (2D; Voigt order xx, yy, xy) or (..., 6, 6) (3D; xx, yy, zz,
   yz, xz, xy), engineering shear strains; each matrix is symmetrised first.
convention: "paper" (the paper's shear-probe normalisation, the default of every command:
   docs/CLI.md) or "engineering".

Returns a dict of arrays of shape C.shape[:-2], one per field of `granvox anisotropy --json`:
G_DC, G_AC, B_DC, U_DC, U_AC, A_G, A_G_defined (bool), A_C, A_C_defined (bool), A_U, A_U_defined (bool), G_V, G_R,
K_V, K_R, min_eigenvalue (numpy scalars for one tensor). The loop runs in C++ without the
GIL.)doc");
    m.def("read_crystals", &read_crystals, py::arg("path"),
          R"doc(The DFT elastic-tensor database of de Jong et al. (2015): gzip or plain pandas-split
JSON, e.g. data/crystals_2015.json.gz of the repository.

Returns a dict: material_id, formula and crystal_system (lists of str), space_group (int64),
elastic_tensor and compliance_tensor (n, 6, 6; GPa and 1/GPa, Voigt order xx yy zz yz xz xy),
elastic_anisotropy (the authors' A^U), K_Voigt, K_Reuss, G_Voigt, G_Reuss (GPa).
Raises granvox.InputError naming the file and record for a bad or missing file.)doc");
    m.def(
        "crystal_system",
        [](int space_group) {
            return std::string(io::to_string(io::crystal_system_of(space_group)));
        },
        py::arg("space_group"),
        "The crystal system (\"triclinic\" ... \"cubic\") of an international space-group number "
        "1..230.");
    m.def("random_tensors", &random_tensors, py::arg("dim") = 3, py::arg("per_delta") = 10000,
          py::arg("deltas") = 41, py::arg("delta_min") = 1e-5, py::arg("delta_max") = 1e5,
          py::arg("seed") = 1, py::arg("convention") = "paper", py::arg("out") = "",
          py::arg("force") = false,
          R"doc(The random-tensor ensemble of `granvox random-tensors` (paper Appendix E, Fig. 2a):
per_delta tensors C = C_cubic + delta C_triclinic for each of `deltas` log-spaced deltas from
delta_min to delta_max, their A_G, A_C, smallest eigenvalue and stability.

Returns a dict: delta (K,), A_G, A_C, min_eigenvalue (K, M) and stable (K, M, bool), and the
seconds spent generating and analysing. With out="FILE.h5" also writes the file the CLI writes
(identical datasets); an existing file is refused unless force=True. Same options, checks and
messages as the CLI.)doc");
    m.def("random_elastic_tensors", &random_elastic_tensors, py::arg("dim"), py::arg("delta"),
          py::arg("count") = 1, py::arg("seed") = 1,
          R"doc(`count` random tensors C = C_cubic + delta C_triclinic (N(0,1) entries, unit
spectral norm), drawn from one mt19937_64 stream of `seed`.

Returns (C, min_eigenvalue, stable): C of shape (count, V, V) with V = 3 (2D) or 6 (3D).)doc");
}

} // namespace granvox::python

PYBIND11_MODULE(granvox, m) {
    namespace gp = granvox::python;
    namespace py = pybind11;
    m.doc() = R"doc(granvox: jammed packings of soft frictionless grains and their elasticity.

The same code as the granvox command line (one C++ library), in 2D and 3D:

Elastic tensors
    anisotropy(C)            A_G, A_C, A^U and the rest, for one tensor or a stack
    elastic_analysis(C)      directional moduli, wave speeds, closest symmetric tensors
    directional_moduli(C, n) E, beta, M (and G, nu) along directions
    wave_modes(C, n)         phase and group velocities and polarisations (Christoffel)
    crystal_symmetry(path)   the symmetry classes found for the crystal database
    read_crystals(path)      the DFT crystal database (data/crystals_2015.json.gz)
    random_tensors(...)      the random cubic + triclinic ensemble of the paper
    random_elastic_tensors   the tensors themselves
Packings
    jam(dim, n, pressure)    a jammed bidisperse packing (periodic cell, FIX or FLEX voxel),
                             or a pressure sweep of them
    read_packing(path)       a packing (or tessellation) written by the CLI or Packing.save
    periodic_packing(...)    a packing of your own grains in a periodic cell
    Packing                  energy, forces, stress, Hessian (scipy.sparse), contacts and
                             rattlers, minimise, moduli (linear response or finite strain)
    moduli(path)             `granvox moduli` on a stored packing or spring network
Workflows
    voxel_modes(dim, plane)  the zero modes of an empty FLEX voxel (`granvox voxel-modes`)
    rearrangements(path)     the first contact change under compression or shear
    tessellate(library, n)   a tessellation of voxel packings, relaxed and measured
    design(library, n)       the search for a designed tessellation (largest A_G, A_C, a target)
    run(config, out)         an ensemble run into one crash-safe store (`granvox run`)
    crystal_networks(path)   the spring networks of the cubic crystals (paper Appendix D)

Every option has the name of the CLI's (--sweep-max -> sweep_max) and the same default; bad
values raise ValueError with the CLI's message in Python's words (sweep_max, not --sweep-max),
bad files granvox.InputError, failed writes
granvox.OutputError. Long calls release the GIL and stop on Ctrl-C (KeyboardInterrupt).
Positions are (N, D) numpy views of the packing's state, elastic tensors (V, V) arrays in Voigt
order, Hessians scipy.sparse.csc_matrix.)doc";
    m.attr("__version__") = std::string(granvox::version_string);

    static py::exception<granvox::io::input_error> input_error(m, "InputError", PyExc_ValueError);
    input_error.doc() = "A bad or unreadable input file; the message names the file and place.";
    static py::exception<granvox::io::output_error> output_error(m, "OutputError", PyExc_OSError);
    output_error.doc() = "A file that cannot be written; an existing file is left as it was.";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p)
                std::rethrow_exception(p);
        } catch (const granvox::io::output_error& e) {
            output_error(e.what());
        } catch (const granvox::io::io_error& e) {
            input_error(e.what());
        } catch (const std::invalid_argument& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        }
    });

    gp::bind_tensors(m);
    gp::bind_packings(m);
    gp::bind_workflows(m);
}
