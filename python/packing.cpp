/// @file packing.cpp  granvox.Packing and the functions that make one (jam, read_packing,
/// periodic_packing) or measure a stored one (moduli): one Python type over every scene the
/// library compiles (instances.hpp), each call dispatched to the scene it holds.
#include <memory>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include "module.hpp"

#include "granvox/instances.hpp"
#include "granvox/io/moduli_store.hpp"
#include "granvox/io/stored_model.hpp"
#include "granvox/model/registry.hpp"
#include "granvox/workflow/jam_sweep.hpp"
#include "granvox/workflow/measure_setup.hpp"

namespace granvox::python {

namespace {

/// A scene, its state (grain coordinates, then free vertex coordinates) and its packing record.
/// The state is shared with the numpy views of it (positions, state): an operation that changes
/// the number of degrees of freedom gives the packing a new state and leaves old views on the
/// old one, so no view ever points to freed memory.
template <class Scene>
struct state_of {
    Scene scene;
    std::shared_ptr<Eigen::VectorXd> x;
    io::packing_record<Scene::dim, double> rec;
    nlohmann::json info; ///< how it was made: the CLI's report of it, where there is one
};

/// Every packing scene: for D = 2, 3, every packing boundary of the registry (model/registry.hpp)
/// with every potential it is built for.
template <int D, class M, class... P>
std::tuple<state_of<typename M::template scene<D, P>>...> states_of_boundary(std::tuple<P...>*);
template <int D, class... M>
auto states_of_dimension(std::tuple<M...>*) -> decltype(std::tuple_cat(
    states_of_boundary<D, M>(static_cast<typename M::potentials*>(nullptr))...));
template <class Tuple>
struct variant_of;
template <class... S>
struct variant_of<std::tuple<S...>> {
    using type = std::variant<S...>;
};
using any_state = typename variant_of<decltype(std::tuple_cat(
    states_of_dimension<2>(static_cast<model::packing_boundaries*>(nullptr)),
    states_of_dimension<3>(static_cast<model::packing_boundaries*>(nullptr))))>::type;

template <class Scene>
any_state make_state(const Scene& s, const Eigen::VectorXd& x,
                     io::packing_record<Scene::dim, double> rec, nlohmann::json info = {}) {
    return state_of<Scene>{s, std::make_shared<Eigen::VectorXd>(x), std::move(rec),
                           std::move(info)};
}

/// The Python object: one state, and a lock that serialises calls from Python threads (each
/// call runs without the GIL).
class packing {
  public:
    explicit packing(any_state s) : s_(std::move(s)) {}
    packing(const packing& o) : s_(o.copy_state()) {}

    /// Calls f(state) with the GIL released and the lock held.
    template <class F>
    decltype(auto) run(F&& f) {
        return released([&]() -> decltype(auto) {
            std::lock_guard<std::mutex> lock(mutex_);
            return std::visit(f, s_);
        });
    }
    /// Calls f(state) with the GIL held (for what builds Python objects; quick).
    template <class F>
    decltype(auto) peek(F&& f) const {
        return std::visit(f, s_);
    }

  private:
    any_state copy_state() const {
        return std::visit(
            [](const auto& st) -> any_state {
                auto c = st;
                c.x = std::make_shared<Eigen::VectorXd>(*st.x);
                return c;
            },
            s_);
    }

    any_state s_;
    mutable std::mutex mutex_;
};

/// Runs f(scene, y) on a copy y of the state, then puts y back: into the same storage when the
/// size is unchanged (views see the new values), else as a new state.
template <class St, class F>
decltype(auto) mutate(St& st, F&& f) {
    Eigen::VectorXd y = *st.x;
    struct put_back {
        St& st;
        Eigen::VectorXd& y;
        ~put_back() {
            if (y.size() == st.x->size())
                *st.x = y;
            else
                st.x = std::make_shared<Eigen::VectorXd>(std::move(y));
        }
    } guard{st, y};
    return f(st.scene, y);
}

/// A view of `rows` x `cols` doubles of the shared state x, from `offset`, that keeps x alive.
py::array_t<double> state_view(const std::shared_ptr<Eigen::VectorXd>& x, py::ssize_t offset,
                               std::vector<py::ssize_t> shape) {
    auto* keep = new std::shared_ptr<Eigen::VectorXd>(x);
    py::capsule owner(keep,
                      [](void* p) { delete static_cast<std::shared_ptr<Eigen::VectorXd>*>(p); });
    return py::array_t<double>(shape, x->data() + offset, owner);
}

template <class Scene>
constexpr bool is_flexible() {
    if constexpr (Scene::has_vertices)
        return Scene::boundary_type::flexible;
    else
        return false;
}

py::dict result_dict(const minimize::result<double>& r) {
    py::dict d;
    d["status"] = std::string(minimize::to_string(r.stat));
    d["converged"] = r.converged();
    d["iterations"] = r.iterations;
    d["evaluations"] = r.evaluations;
    d["energy"] = r.energy;
    d["max_force"] = r.max_force;
    d["diagnosis"] = r.diagnosis;
    return d;
}

/// dU/dx at the state of st, over every degree of freedom.
template <class St>
Eigen::VectorXd gradient_of(St& st) {
    Eigen::VectorXd g(st.scene.dof());
    st.scene.energy_gradient(*st.x, g);
    return g;
}

/// The state of st measured as `granvox jam` reports a packing (no iterations, no time).
template <class St>
workflow::packing_report report_now(St& st) {
    const Eigen::VectorXd g = gradient_of(st);
    return workflow::report_of(st.scene, *st.x, g.size() ? g.cwiseAbs().maxCoeff() : 0.0, 0, 0.0);
}

/// The record of state st as it is now: positions, radii, cell, vertices, and the measured
/// results (workflow::results_of: phi, pressure, energy, max_force, the contact counts and
/// overlap_depth; no minimisation, so no force_floor or iterations).
template <class St>
auto current_record(St& st) {
    auto rec = st.rec;
    io::set_state_fields(rec, st.scene, *st.x);
    auto results = workflow::results_of(report_now(st));
    for (const char* unmeasured : {"force_floor", "iterations"}) // no minimisation here
        results.erase(unmeasured);
    rec.results = std::move(results);
    return rec;
}

packing jam_py(int dim, int n, double pressure, std::uint64_t seed, const std::string& protocol,
               const std::string& potential, const std::string& boundary, const std::string& shape,
               const std::string& angles, const std::string& flex_plane,
               const std::string& wall_form, int sweep, double sweep_max,
               const std::string& minimizer, double tol, double dt, const std::string& out,
               const std::string& xyz, bool force, std::vector<packing>* sweep_out) {
    workflow::jam_setup o;
    o.dim = dim;
    o.n = n;
    o.pressure = pressure;
    o.seed = seed;
    o.protocol = protocol;
    o.potential = potential;
    o.b.kind_name = boundary;
    o.b.shape_name = shape;
    o.b.angles = angles;
    o.b.plane_name = flex_plane;
    o.b.form_name = wall_form;
    o.m.name = minimizer;
    o.m.choice.force_tol = tol;
    o.m.choice.dt0 = dt;
    // The checks of `granvox jam`, in its order.
    workflow::check_jam_setup(o);
    workflow::check_jam_sweep(o, sweep, sweep_max);
    workflow::check_jam_outputs(out, xyz, force);

    std::vector<any_state> states = released([&] {
        return workflow::with_dimension_and_potential(o, [&]<int D, class P>() {
            std::vector<any_state> made;
            std::vector<io::packing_record<D, double>> records;
            const auto jr = workflow::jam_and_sweep<D, P>(
                o, sweep, sweep_max,
                [&](auto& s, const Eigen::VectorXd& x, io::packing_record<D, double> rec,
                    const workflow::packing_report& r) {
                    nlohmann::json info = workflow::to_json(r);
                    info["target_pressure"] = rec.protocol.at("target_pressure");
                    records.push_back(rec);
                    made.push_back(make_state(s, x, std::move(rec), std::move(info)));
                });
            std::visit([&](auto& st) { st.info["minimisations"] = jr.steps; }, made.front());
            if (!out.empty())
                workflow::write_jam_outputs<D>(out, xyz, records,
                                               io::writer::this_one); // other threads may run
            return made;
        });
    });
    for (std::size_t k = 1; k < states.size(); ++k)
        sweep_out->emplace_back(std::move(states[k]));
    return packing(std::move(states.front()));
}

packing read_packing_py(const std::string& path, const std::string& group, int dim) {
    return packing(released([&] {
        return io::with_stored_model(
            path, group, dim,
            [&](auto& s, const Eigen::VectorXd& x, const auto& rec,
                const std::string& g) -> any_state {
                if constexpr (std::is_same_v<
                                  std::decay_t<decltype(rec)>,
                                  io::packing_record<std::decay_t<decltype(s)>::dim, double>>) {
                    nlohmann::json info = {{"file", path}, {"path", g}};
                    return make_state(s, x, rec, std::move(info));
                } else {
                    throw io::input_error(path, "'" + g + "' holds a " + io::model_name(rec) +
                                                    ", which is not a granvox.Packing yet "
                                                    "(granvox.moduli measures it)");
                }
            });
    }));
}

template <int D, class Potential>
any_state periodic_state(const py::array_t<double, py::array::c_style | py::array::forcecast>& cell,
                         const Eigen::VectorXd& radius, const Eigen::VectorXd& x) {
    mat<D, double> h;
    for (int a = 0; a < D; ++a)
        for (int b = 0; b < D; ++b)
            h(a, b) = cell.at(a, b);
    if (!h.allFinite() || !(h.determinant() > 0))
        throw py::value_error("cell must be finite with a positive determinant (lattice vectors "
                              "as columns)");
    periodic_scene<D, Potential, double> s(periodic<D, double>(h), radius);
    io::packing_record<D, double> rec;
    rec.cell = h;
    rec.potential = std::string(Potential::name());
    return make_state(s, x, std::move(rec), {{"made_by", "periodic_packing"}});
}

packing
periodic_packing(const py::array_t<double, py::array::c_style | py::array::forcecast>& cell,
                 const py::array_t<double, py::array::c_style | py::array::forcecast>& radius,
                 const py::array_t<double, py::array::c_style | py::array::forcecast>& positions,
                 const std::string& potential) {
    if (cell.ndim() != 2 || cell.shape(0) != cell.shape(1) ||
        (cell.shape(0) != 2 && cell.shape(0) != 3))
        throw py::value_error("cell must be a 2 x 2 or 3 x 3 matrix (lattice vectors as columns)");
    const int D = int(cell.shape(0));
    if (radius.ndim() != 1 || radius.shape(0) < 1)
        throw py::value_error("radius must be a 1-D array of at least one radius");
    const Eigen::Index n = radius.shape(0);
    if (positions.ndim() != 2 || positions.shape(0) != n || positions.shape(1) != D)
        throw py::value_error("positions must have shape (" + std::to_string(n) + ", " +
                              std::to_string(D) + ")");
    const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(radius.data(), n);
    if (!r.allFinite())
        throw py::value_error("non-finite radius");
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(positions.data(), D * n);
    if (!x.allFinite())
        throw py::value_error("non-finite coordinate");
    if (!names_potential(potential))
        throw parameter_error("{potential} must be " + potential_choices() + ", got '" + potential +
                              "'");
    return packing(with_named_potential(potential, [&]<class P>() {
        return D == 2 ? periodic_state<2, P>(cell, r, x) : periodic_state<3, P>(cell, r, x);
    }));
}

/// The measurement options (--method ... --hessian-eigenvalues and the finite-strain
/// relaxation's minimiser), checked as `granvox moduli` checks them.
elastic::measure_params<double>
measure_params_of(const std::string& method, const std::string& definition, double step,
                  const std::string& scheme, const std::string& factorisation,
                  const std::string& convention, int hessian_eigenvalues,
                  const std::string& minimizer, double tol, double dt,
                  double balance_tol = elastic::measure_params<double>{}.balance_tol) {
    workflow::moduli_names names;
    names.method = method;
    names.definition = definition;
    names.scheme = scheme;
    names.factorisation = factorisation;
    names.convention = convention;
    elastic::measure_params<double> m;
    m.finite.gamma = step;
    m.linear.hessian_eigenvalues = hessian_eigenvalues;
    m.balance_tol = balance_tol;
    workflow::finish_moduli_options(names, m);
    m.finite.relax =
        minimizer_of(minimizer, tol, dt, minimize::choice<double>{}.max_iterations).choice;
    return m;
}

/// `granvox moduli --json` on a stored packing: the same fields (and, with store, the same
/// file), C and the other matrices as arrays.
py::dict moduli_py(const std::string& in, const std::string& path, int dim,
                   const elastic::measure_params<double>& m, bool store) {
    auto [table, extra] = released([&] {
        return io::with_stored_model(
            in, path, dim,
            [&](auto& s, const Eigen::VectorXd& x, const auto& rec, const std::string& g) {
                constexpr int D = std::decay_t<decltype(s)>::dim;
                io::require_force_balance(s, x, m.balance_tol, in, g, workflow::balance_why);
                const auto r = elastic::measure(s, x, m);
                const std::string stored = store ? io::store_moduli<D>(in, g, r) : std::string();
                const nlohmann::json more = {
                    {"command", "moduli"},
                    {"in", in},
                    {"path", g},
                    {"model", io::model_name(rec)},
                    {"potential", rec.potential},
                    {"boundary", rec.boundary},
                    {"stored", stored.empty() ? nlohmann::json(nullptr) : nlohmann::json(stored)}};
                return std::pair(elastic::fields(r), more);
            });
    });
    py::dict d = to_python(table);
    for (const auto& [k, v] : extra.items())
        d[py::str(k)] = to_python(v);
    return d;
}

using any_network = std::variant<contact_network<2, double>, contact_network<3, double>>;

template <int D>
py::dict contacts_dict(const contact_network<D, double>& c) {
    const auto m = py::ssize_t(c.contacts.size());
    const auto n = py::ssize_t(c.rattler.size());
    py::array_t<std::int64_t> i(m), j(m), face(m), image({m, py::ssize_t(D)}), count(n);
    py::array_t<double> r({m, py::ssize_t(D)}), overlap(m);
    py::array_t<bool> rattler(n);
    auto im = image.mutable_unchecked<2>();
    auto rr = r.mutable_unchecked<2>();
    for (py::ssize_t k = 0; k < m; ++k) {
        const auto& e = c.contacts[std::size_t(k)];
        i.mutable_at(k) = e.i;
        j.mutable_at(k) = e.j;
        face.mutable_at(k) = e.face;
        overlap.mutable_at(k) = e.overlap;
        for (int a = 0; a < D; ++a) {
            im(k, a) = e.image[a];
            rr(k, a) = e.r[a];
        }
    }
    for (py::ssize_t k = 0; k < n; ++k) {
        rattler.mutable_at(k) = c.rattler[std::size_t(k)];
        count.mutable_at(k) = c.count[std::size_t(k)];
    }
    py::dict d;
    d["i"] = i;
    d["j"] = j;
    d["image"] = image;
    d["r"] = r;
    d["overlap"] = overlap;
    d["face"] = face;
    d["rattler"] = rattler;
    d["count"] = count;
    d["n_contacts"] = c.n_contacts;
    d["n_rattlers"] = c.n_rattlers;
    d["n_wall_contacts"] = c.n_wall_contacts;
    d["isostatic_contacts"] = c.isostatic_count();
    d["excess_contacts"] = c.excess();
    d["zero_modes"] = c.zero_modes;
    return d;
}

#define GRANVOX_MODULI_ARGS                                                                        \
    py::arg("method") = "linear", py::arg("definition") = "stress",                                \
    py::arg("step") = elastic::finite_strain_params<double>{}.gamma,                               \
    py::arg("scheme") = "forward", py::arg("factorisation") = "automatic",                         \
    py::arg("convention") = "paper", py::arg("hessian_eigenvalues") = 0,                           \
    py::arg("minimizer") = "fire2", py::arg("tol") = 1e-14, py::arg("dt") = 0.05

} // namespace

void bind_packings(py::module_& m) {
    py::class_<packing> cls(m, "Packing", R"doc(A packing: grains in a periodic cell or inside
walls (a voxel or a tessellation), with its state, the coordinates the energy depends on: the
grains' (N x D), then those of the free boundary vertices.

Made by granvox.jam, granvox.read_packing or granvox.periodic_packing. `positions` and `state`
are numpy views of the state (writing into them moves the grains); every other method computes
at the current state. Calls release the GIL; one packing serves one call at a time.)doc");
    cls.def(py::init<const packing&>(), py::arg("other"), "A copy with its own state.")
        .def("__copy__", [](const packing& p) { return packing(p); })
        .def(
            "__deepcopy__", [](const packing& p, py::dict) { return packing(p); }, py::arg("memo"))
        .def_property_readonly(
            "dim",
            [](const packing& p) { return p.peek([](const auto& st) { return st.scene.dim; }); },
            "The dimension, 2 or 3.")
        .def_property_readonly(
            "n",
            [](const packing& p) {
                return p.peek([](const auto& st) { return long(st.scene.size()); });
            },
            "The number of grains N.")
        .def_property_readonly(
            "dof",
            [](const packing& p) {
                return p.peek([](const auto& st) { return long(st.scene.dof()); });
            },
            "The number of degrees of freedom: D N, plus D per free boundary vertex.")
        .def_property_readonly(
            "boundary",
            [](const packing& p) {
                return p.peek([](const auto& st) {
                    return std::string(model::boundary_name_of<std::decay_t<decltype(st.scene)>>());
                });
            },
            "\"pbc\" (periodic cell), \"fix\" (fixed walls) or \"flex\" (flexible walls).")
        .def_property_readonly(
            "potential",
            [](const packing& p) {
                return p.peek([](const auto& st) {
                    return std::string(std::decay_t<decltype(st.scene)>::potential_type::name());
                });
            },
            "The pair potential: \"harmonic\" or \"hertzian\".")
        .def_property_readonly(
            "lattice",
            [](const packing& p) {
                return p.peek([](const auto& st) { return long(st.rec.lattice); });
            },
            "Voxels per side: 1 for a periodic cell or one voxel, n for an n^D tessellation.")
        .def_property(
            "positions",
            [](const packing& p) {
                return p.peek([](const auto& st) {
                    return state_view(st.x, 0,
                                      {py::ssize_t(st.scene.size()), py::ssize_t(st.scene.dim)});
                });
            },
            [](packing& p,
               const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
                p.peek([&](const auto& st) {
                    const Eigen::Index n = st.scene.size();
                    if (a.ndim() != 2 || a.shape(0) != n || a.shape(1) != st.scene.dim)
                        throw py::value_error("positions must have shape (" + std::to_string(n) +
                                              ", " + std::to_string(st.scene.dim) + ")");
                    st.x->head(st.scene.grain_dof()) =
                        Eigen::Map<const Eigen::VectorXd>(a.data(), st.scene.grain_dof());
                });
            },
            "Grain centres (N, D): a writable view of the state (unwrapped in a periodic cell).")
        .def_property_readonly(
            "state",
            [](const packing& p) {
                return p.peek([](const auto& st) {
                    return state_view(st.x, 0, {py::ssize_t(st.x->size())});
                });
            },
            "Every degree of freedom (dof,): the grains' coordinates, then the free vertices'; a "
            "writable view.")
        .def_property_readonly(
            "radius",
            [](const packing& p) {
                return p.peek([](const auto& st) {
                    return adopt(Eigen::VectorXd(st.scene.radius()),
                                 {py::ssize_t(st.scene.size())});
                });
            },
            "Grain radii (N,), a copy.")
        .def_property_readonly(
            "cell",
            [](const packing& p) {
                return p.peek([](const auto& st) {
                    if constexpr (std::decay_t<decltype(st.scene)>::has_vertices)
                        return matrix_array(st.rec.cell);
                    else
                        return matrix_array(st.scene.boundary().cell());
                });
            },
            "Periodic cell: the lattice vectors as columns (D, D). Walls: the edge matrix of one "
            "voxel at rest.")
        .def_property_readonly(
            "vertices",
            [](const packing& p) {
                return p.peek([](const auto& st) {
                    return matrix_array(st.scene.vertex_positions(*st.x).transpose().eval());
                });
            },
            "Boundary vertex positions (V, D), free and held ((0, D) in a periodic cell).")
        .def_property_readonly(
            "free_vertex_count",
            [](const packing& p) {
                return p.peek([](const auto& st) { return st.scene.free_vertices(); });
            },
            "The number of free boundary vertices (in the state); the file's 'free_vertices' is "
            "the per-vertex mask.")
        .def_property_readonly(
            "info",
            [](const packing& p) {
                return p.peek([](const auto& st) { return to_python(st.info); });
            },
            "How the packing was made: for granvox.jam the CLI's `jam --json` report of it "
            "(N, phi, pressure, ..., target_pressure); for read_packing its file and group.")
        .def_property_readonly(
            "record",
            [](const packing& p) {
                return p.peek([](const auto& st) {
                    py::dict d;
                    d["protocol_name"] = st.rec.protocol_name;
                    d["protocol"] = st.rec.protocol;
                    d["results"] = st.rec.results;
                    d["seed"] = st.rec.seed;
                    d["shape"] = st.rec.shape;
                    d["wall_form"] = st.rec.wall_form;
                    d["flex_plane"] = st.rec.flex_plane;
                    d["library_version"] = st.rec.library_version;
                    return d;
                });
            },
            "The stored record's metadata: protocol name and parameters, results as made or "
            "read, seed, voxel shape, wall form, FLEX plane.")
        .def(
            "energy",
            [](packing& p) {
                return p.run([](auto& st) { return double(st.scene.energy(*st.x)); });
            },
            "The energy U at the current state.")
        .def(
            "gradient",
            [](packing& p) {
                return p.run([](auto& st) {
                    Eigen::VectorXd g = gradient_of(st);
                    const auto size = py::ssize_t(g.size());
                    return adopt(std::move(g), {size});
                });
            },
            "dU/dx over every degree of freedom (dof,).")
        .def(
            "forces",
            [](packing& p) {
                return p.run([](auto& st) {
                    Eigen::VectorXd g = gradient_of(st);
                    g = -g;
                    g.conservativeResize(st.scene.grain_dof());
                    return adopt(std::move(g),
                                 {py::ssize_t(st.scene.size()), py::ssize_t(st.scene.dim)});
                });
            },
            "The force on every grain, -dU/dx (N, D).")
        .def(
            "stress",
            [](packing& p) {
                return p.run([](auto& st) { return matrix_array(st.scene.stress(*st.x)); });
            },
            "The stress tensor (D, D): (1/V) dU/de at zero strain.")
        .def(
            "pressure",
            [](packing& p) {
                return p.run([](auto& st) { return double(st.scene.pressure(*st.x)); });
            },
            "The pressure, trace(stress) / D.")
        .def(
            "packing_fraction",
            [](packing& p) {
                return p.run([](auto& st) { return double(st.scene.packing_fraction(*st.x)); });
            },
            "Grain volume over the volume of the cell (or inside the walls).")
        .def(
            "volume",
            [](packing& p) {
                return p.run([](auto& st) { return double(st.scene.volume(*st.x)); });
            },
            "The volume (2D: area) of the cell or inside the walls.")
        .def(
            "hessian",
            [](packing& p) { return p.run([](auto& st) { return st.scene.hessian(*st.x); }); },
            "The Hessian d2U/dx2 (dof, dof) as a scipy.sparse.csc_matrix.")
        .def(
            "contacts",
            [](packing& p) {
                auto net = p.run(
                    [](auto& st) { return any_network(contact_network_of(st.scene, *st.x)); });
                return std::visit([](const auto& c) { return contacts_dict(c); }, net);
            },
            R"doc(The contact network at the current state: every overlapping pair, and the
rattlers (grains with fewer than D + 1 contacts, removed until none is left).

Returns a dict: i, j (int64; j = -1 for a wall, j = i for a grain's own image), image (M, D)
(the image of j), r (M, D) (from i to j's image, or to the foot on the wall), overlap (M,),
face (M,) (the wall face, -1 for grains), rattler (N, bool), count (N, contacts per
non-rattler), n_contacts (of non-rattlers), n_rattlers, n_wall_contacts, isostatic_contacts,
excess_contacts, zero_modes.)doc")
        .def(
            "report",
            [](packing& p) {
                const nlohmann::json j =
                    p.run([](auto& st) { return workflow::to_json(report_now(st)); });
                return to_python(j);
            },
            "The state measured as `granvox jam --json` reports it: N, phi, pressure, energy, "
            "max_force, contacts, rattlers, isostatic_contacts, excess_contacts (iterations and "
            "seconds 0).")
        .def(
            "minimize",
            [](packing& p, const std::string& minimizer, double tol, double dt,
               long max_iterations) {
                const auto mo = minimizer_of(minimizer, tol, dt, max_iterations);
                return result_dict(p.run([&](auto& st) {
                    return mutate(st, [&](auto& s, Eigen::VectorXd& y) {
                        return minimize::run(s, y, mo.choice);
                    });
                }));
            },
            py::arg("minimizer") = "fire2", py::arg("tol") = 1e-14, py::arg("dt") = 0.05,
            py::arg("max_iterations") = 10'000'000,
            R"doc(Minimises the energy from the current state, in place.

minimizer: "fire2" (FIRE 2.0), "fire", "lbfgs" or "newton"; tol: converged when every
|dU/dx_i| <= tol; dt: FIRE's initial time step; max_iterations: the cap.
Returns a dict: status ("converged", "max_iterations", "non_finite", "stalled"), converged,
iterations, evaluations, energy, max_force, diagnosis (why it stopped, when not converged).)doc")
        .def(
            "moduli",
            [](packing& p, const std::string& method, const std::string& definition, double step,
               const std::string& scheme, const std::string& factorisation,
               const std::string& convention, int hessian_eigenvalues, const std::string& minimizer,
               double tol, double dt) {
                const auto prm =
                    measure_params_of(method, definition, step, scheme, factorisation, convention,
                                      hessian_eigenvalues, minimizer, tol, dt);
                const auto table = p.run([&](auto& st) {
                    return elastic::fields(elastic::measure(st.scene, *st.x, prm));
                });
                return to_python(table);
            },
            GRANVOX_MODULI_ARGS,
            R"doc(The elastic modulus tensor of the packing at its (relaxed) state.

method: "linear" (exact linear response) or "finite" (the paper's finite strains: strain by
step, relax with minimizer/tol/dt, difference by scheme "forward" or "central");
definition: "stress" (the paper's) or "energy"; factorisation: "automatic", "simplicial" or
"supernodal" (CHOLMOD); convention: "paper" or "engineering" for the anisotropy measures;
hessian_eigenvalues: how many of the Hessian's smallest eigenvalues to report.
Returns the fields of `granvox moduli --json` as a dict: C_stress and C_energy (V, V), the
eigenvalues, G_DC ... A_G, A_C, A_U, flags, ok, seconds, ...)doc")
        .def(
            "hold_vertices",
            [](packing& p) {
                p.run([](auto& st) {
                    if constexpr (std::decay_t<decltype(st.scene)>::has_vertices)
                        mutate(st, [](auto& s, Eigen::VectorXd& y) { y = s.hold_vertices(y); });
                    else
                        throw py::value_error("a periodic cell has no boundary vertices");
                });
            },
            "Holds every boundary vertex where it is (walls only).")
        .def(
            "set_free",
            [](packing& p, const std::vector<bool>& mask) {
                p.run([&](auto& st) {
                    using Scene = std::decay_t<decltype(st.scene)>;
                    if constexpr (is_flexible<Scene>()) {
                        if (long(mask.size()) != st.scene.vertices())
                            throw py::value_error("mask needs one entry per vertex (" +
                                                  std::to_string(st.scene.vertices()) + ")");
                        mutate(st, [&](auto& s, Eigen::VectorXd& y) { y = s.set_free(y, mask); });
                    } else {
                        throw py::value_error("only flexible walls have vertices to free");
                    }
                });
            },
            py::arg("mask"),
            "Frees the vertices marked True and holds the others (flexible walls).")
        .def(
            "save",
            [](packing& p, const std::string& path, const std::string& group, bool force) {
                io::check_new_output(path, force); // docs/CLI.md: no silent overwrite
                p.run([&](auto& st) {
                    const auto rec = current_record(st);
                    io::write_h5_atomically(
                        path, "python", [&](io::h5_file& f) { io::write_packing(f, group, rec); },
                        io::writer::this_one); // an interpreter may run other threads
                });
            },
            py::arg("path"), py::arg("group") = "packing", py::arg("force") = false,
            "Writes the packing as it is now into a new HDF5 file (written atomically): the "
            "format of `granvox jam`, readable by the CLI and read_packing; the results (phi, "
            "pressure, energy, max_force, contacts, rattlers) are measured at the current state. "
            "An existing file is refused (OutputError) unless force=True.")
        .def(
            "_time_gradient",
            [](packing& p, long repeats) {
                return p.run([&](auto& st) {
                    Eigen::VectorXd g(st.scene.dof());
                    st.scene.energy_gradient(*st.x, g); // neighbour lists built
                    const auto t0 = std::chrono::steady_clock::now();
                    for (long k = 0; k < repeats; ++k)
                        st.scene.energy_gradient(*st.x, g);
                    return seconds_since(t0) / double(std::max(repeats, 1L));
                });
            },
            py::arg("repeats"),
            "Seconds per energy-and-gradient evaluation in a C++ loop of `repeats` (for "
            "tools/bench_python.py: the cost of a call without Python).")
        .def("__repr__", [](const packing& p) {
            return p.peek([](const auto& st) {
                using Scene = std::decay_t<decltype(st.scene)>;
                return "<granvox.Packing " + std::to_string(Scene::dim) + "D " +
                       std::string(model::boundary_name_of<Scene>()) + " " +
                       std::string(Scene::potential_type::name()) +
                       " N=" + std::to_string(st.scene.size()) + ">";
            });
        });

    const workflow::jam_setup jam_defaults;
    m.def(
        "jam",
        [](int dim, int n, double pressure, std::uint64_t seed, const std::string& protocol,
           const std::string& potential, const std::string& boundary, const std::string& shape,
           const std::string& angles, const std::string& flex_plane, const std::string& wall_form,
           int sweep, double sweep_max, const std::string& minimizer, double tol, double dt,
           const std::string& out, const std::string& xyz, bool force) -> py::object {
            std::vector<packing> rest;
            packing first = jam_py(dim, n, pressure, seed, protocol, potential, boundary, shape,
                                   angles, flex_plane, wall_form, sweep, sweep_max, minimizer, tol,
                                   dt, out, xyz, force, &rest);
            if (sweep <= 1)
                return py::cast(std::move(first));
            py::list all;
            all.append(py::cast(std::move(first)));
            for (auto& p : rest)
                all.append(py::cast(std::move(p)));
            return all;
        },
        // The defaults of the one setup every route starts from (workflow::jam_setup); n and
        // pressure have none, and are keywords: jam(n=64, pressure=1e-4) reads as it is meant.
        py::arg("dim") = jam_defaults.dim, py::kw_only(), py::arg("n"), py::arg("pressure"),
        py::arg("seed") = jam_defaults.seed, py::arg("protocol") = jam_defaults.protocol,
        py::arg("potential") = jam_defaults.potential,
        py::arg("boundary") = jam_defaults.b.kind_name,
        py::arg("shape") = jam_defaults.b.shape_name, py::arg("angles") = "",
        py::arg("flex_plane") = jam_defaults.b.plane_name,
        py::arg("wall_form") = jam_defaults.b.form_name, py::arg("sweep") = 0,
        py::arg("sweep_max") = 1e-2, py::arg("minimizer") = jam_defaults.m.name,
        py::arg("tol") = jam_defaults.m.choice.force_tol, py::arg("dt") = jam_defaults.m.choice.dt0,
        py::arg("out") = "", py::arg("xyz") = "", py::arg("force") = false,
        R"doc(`granvox jam`: a bidisperse packing of n grains (n/2 of diameter 1, n/2 of 1.4)
jammed to the target pressure, in a periodic cell (boundary="pbc") or a voxel with fixed
("fix") or flexible ("flex") walls of the given shape ("cubic", "rhombohedral", "triclinic",
or angles="A,B,C" in degrees) .

protocol: "fast" (the default: the paper's ensemble at a fraction of its cost), "paper" (slow
growth from phi = 0.005, the paper's) or "enthalpy" (periodic only: the enthalpy minimised over
the positions and the cell's scale); potential: "harmonic" or "hertzian" (periodic only); minimizer, tol, dt: every relaxation's; sweep=K >= 2 then
compresses, the cell fixed, through K log-spaced pressures up to sweep_max and returns the K
packings as a list. out="FILE.h5" (and xyz="FILE.xyz") write the files the CLI writes, bit for
bit; existing files are refused unless force=True. Same options, defaults, checks and messages as the CLI; RuntimeError when jamming fails.)doc");
    m.def("read_packing", &read_packing_py, py::arg("path"), py::arg("group") = "",
          py::arg("dim") = 0,
          R"doc(The packing stored in group `group` of an HDF5 file written by `granvox jam`,
`sweep`, `tessellate` or Packing.save (default "packing"; a sweep entry is "sweep/03").
dim: the dimension expected (0: the file's). Raises granvox.InputError with the CLI's message
for a missing file or group, another dimension or a record that does not fit.)doc");
    m.def("periodic_packing", &periodic_packing, py::arg("cell"), py::arg("radius"),
          py::arg("positions"), py::arg("potential") = "harmonic",
          R"doc(A packing of your own grains in a periodic cell.

cell: (D, D), the lattice vectors as columns (D = 2 or 3); radius: (N,); positions: (N, D);
potential: "harmonic" or "hertzian". The state is a copy of positions.)doc");
    m.def(
        "moduli",
        [](const std::string& path, const std::string& group, int dim, const std::string& method,
           const std::string& definition, double step, const std::string& scheme,
           const std::string& factorisation, const std::string& convention, int hessian_eigenvalues,
           const std::string& minimizer, double tol, double dt, bool out, double balance_tol) {
            const auto prm =
                measure_params_of(method, definition, step, scheme, factorisation, convention,
                                  hessian_eigenvalues, minimizer, tol, dt, balance_tol);
            return moduli_py(path, group, dim, prm, out);
        },
        py::arg("path"), py::arg("group") = "", py::arg("dim") = 0, GRANVOX_MODULI_ARGS,
        py::arg("out") = false,
        py::arg("balance_tol") = elastic::measure_params<double>{}.balance_tol,
        R"doc(`granvox moduli --json` on the packing stored in group `group` of the file `path`
(--in, --path, --dim of the CLI; as read_packing takes them): the same dict, the same numbers,
C and the other matrices as arrays. out=True stores the result into the file as
<group>/moduli/<method>, as --out does. A state off force balance (max |dU/dx| above
balance_tol, 1e-12) is refused with InputError, as the CLI refuses it; a larger balance_tol
accepts it (the result's balance_tolerance says so). The other options are Packing.moduli's.)doc");
}

} // namespace granvox::python
