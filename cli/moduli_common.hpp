/// @file moduli_common.hpp  What `granvox moduli` and `granvox sweep` share: the modulus tensor of
/// a relaxed packing by linear response or by the paper's finite strains, its spectrum, its
/// anisotropy and flags, printed as text or JSON and stored as an HDF5 group (docs/FORMAT.md).
#pragma once

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "analysis.hpp"
#include "granvox/elastic/finite_strain.hpp"
#include "granvox/elastic/linear_response.hpp"
#include "granvox/io/packing.hpp"
#include "packing_common.hpp"

namespace granvox::cli {

/// How C is computed.
enum class moduli_method { linear, finite };

inline constexpr enum_names<moduli_method, 2> moduli_method_names{
    "method", {{{moduli_method::linear, "linear"}, {moduli_method::finite, "finite"}}}};

inline std::string_view to_string(moduli_method m) {
    return moduli_method_names.name(m);
}

/// The value of a command-line option from its table: a usage error (exit 2) names the option,
/// what it accepts and what it got.
template <class E, std::size_t K>
E parse_option(const enum_names<E, K>& names, std::string_view option, std::string_view s) {
    try {
        return names.parse(s);
    } catch (const std::invalid_argument&) {
        throw usage_error(std::string(option) + " must be " + names.expected() + ", got '" +
                          std::string(s) + "'");
    }
}

inline moduli_method parse_moduli_method(std::string_view s) {
    return parse_option(moduli_method_names, "--method", s);
}

inline elastic::difference parse_scheme(std::string_view s) {
    return parse_option(elastic::difference_names, "--scheme", s);
}

inline elastic::definition parse_definition_option(std::string_view s) {
    return parse_option(elastic::definition_names, "--definition", s);
}

/// --factorisation: automatic | simplicial | supernodal (the last only where CHOLMOD is built).
inline elastic::factorisation parse_factorisation_option(std::string_view s) {
    const auto f = parse_option(elastic::factorisation_names, "--factorisation", s);
    if (f == elastic::factorisation::supernodal && !elastic::have_supernodal<double>)
        throw usage_error("--factorisation supernodal: this granvox was built without CHOLMOD "
                          "(install libsuitesparse-dev and reconfigure)");
    return f;
}

/// One sentence per method and definition, as printed.
inline const char* describe(moduli_method m) {
    return m == moduli_method::linear
               ? "linear response, C = (1/V) (d2U/de de - Xi^T H^+ Xi), rattlers and "
                 "translations removed"
               : "finite strain (paper protocol): affine step, relax grains, difference";
}

inline const char* describe(elastic::definition d) {
    return d == elastic::definition::stress
               ? "stress slope C_mn = d sigma_n / d e_m (the paper's dSigma_n/dgamma_m with the "
                 "strain sign; row m = strain, column n = stress)"
               : "energy C_mn = (1/V) d2W/de_m de_n (symmetric)";
}

/// Voigt labels in storage order.
template <int D>
std::vector<std::string> voigt_labels() {
    if constexpr (D == 2)
        return {"xx", "yy", "xy"};
    else
        return {"xx", "yy", "zz", "yz", "xz", "xy"};
}

/// Options of a modulus computation, from the command line.
struct moduli_options {
    moduli_method method = moduli_method::linear;
    elastic::definition def = elastic::definition::stress;
    double step = 1e-9; ///< finite: strain step gamma
    elastic::difference scheme = elastic::difference::forward;
    minimizer_choice relax; ///< finite: relaxation after each strain (tol 1e-14)
    convention conv = convention::paper;
    int hessian_eigenvalues = 4;
    elastic::factorisation factor = elastic::factorisation::automatic; ///< linear response
};

/// An eigenvalue of C counts as negative below -negative_eigenvalue_tol max |eigenvalue|.
inline constexpr double negative_eigenvalue_tol = 1e-12;

/// Everything measured for one packing.
template <int D>
struct moduli_outcome {
    moduli_method method = moduli_method::linear;
    elastic::definition def = elastic::definition::stress;
    voigt_matrix<D, double> C_energy, C_stress;        ///< by `method`
    elastic::linear_response_result<D, double> linear; ///< always computed (Hessian, rattlers)
    std::optional<elastic::finite_strain_result<D, double>> finite;
    voigt_vector<D, double> eig_energy, eig_stress; ///< of the symmetric parts, ascending
    tensor_report analysis;                         ///< of C(def), symmetrised
    double asymmetry_stress = 0;                    ///< |C^S - C^S^T| / |C^S|
    long negative_eigenvalues = 0;                  ///< of C(def)
    double finite_vs_linear = std::numeric_limits<double>::quiet_NaN(); ///< |C_f - C_l| / |C_l|
    double pressure = 0, phi = 0;
    long n = 0;
    std::vector<std::string> flags;
    bool ok = true;
    double seconds = 0;       ///< the method itself
    double seconds_total = 0; ///< everything, the linear response of a finite run included

    const voigt_matrix<D, double>& C() const {
        return def == elastic::definition::energy ? C_energy : C_stress;
    }
    const voigt_vector<D, double>& eigenvalues() const {
        return def == elastic::definition::energy ? eig_energy : eig_stress;
    }
};

/// C of the relaxed packing (s, x) by o.method; never throws on an unstable or ill-conditioned
/// packing: what went wrong is in flags and ok.
template <class Scene>
moduli_outcome<Scene::dim> compute_moduli(Scene& s, const Eigen::VectorXd& x,
                                          const moduli_options& o) {
    constexpr int D = Scene::dim;
    const auto t0 = std::chrono::steady_clock::now();
    moduli_outcome<D> r;
    r.method = o.method;
    r.def = o.def;
    r.n = long(s.size());
    r.pressure = double(s.pressure(x));
    r.phi = double(s.packing_fraction());

    elastic::linear_response_params<double> lp;
    lp.hessian_eigenvalues = o.hessian_eigenvalues;
    lp.factorisation = o.factor;
    r.linear = elastic::linear_response(s, x, lp);
    if (!r.linear.ok) {
        r.ok = false;
        r.flags.push_back("linear response not ok: " + r.linear.diagnosis);
    }
    if (o.method == moduli_method::linear) {
        r.C_energy = r.linear.C_energy;
        r.C_stress = r.linear.C_stress;
        r.seconds = r.linear.seconds_total;
    } else {
        elastic::finite_strain_params<double> fp;
        fp.gamma = o.step;
        fp.scheme = o.scheme;
        r.finite = elastic::finite_strain(
            s, x, fp, [&](auto& sc, Eigen::VectorXd& y) { return run_minimizer(sc, y, o.relax); });
        r.C_energy = r.finite->C_energy;
        r.C_stress = r.finite->C_stress;
        r.seconds = r.finite->seconds;
        if (!r.finite->ok) {
            r.ok = false;
            r.flags.push_back("finite strain not ok: " + r.finite->diagnosis);
        }
        const auto& cl = r.linear.C(o.def);
        r.finite_vs_linear = (r.C() - cl).norm() / cl.norm();
    }
    r.eig_energy = elastic::moduli_eigenvalues<D, double>(r.C_energy);
    r.eig_stress = elastic::moduli_eigenvalues<D, double>(r.C_stress);
    r.asymmetry_stress = elastic::asymmetry<D, double>(r.C_stress);
    r.analysis = analyse<D>(Eigen::MatrixXd(r.C()), o.conv);

    const auto& ev = r.eigenvalues();
    const double scale = ev.cwiseAbs().maxCoeff();
    for (int k = 0; k < ev.size(); ++k)
        if (ev[k] < -negative_eigenvalue_tol * scale)
            ++r.negative_eigenvalues;
    if (r.negative_eigenvalues > 0) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "C has %ld negative eigenvalue(s), min %.6e: boundary-stabilised / "
                      "unstable direction",
                      r.negative_eigenvalues, ev[0]);
        r.flags.push_back(text);
    }
    if (!r.analysis.a.A_C_defined)
        r.flags.push_back("A_C undefined (G_DC B_DC <= 0)");
    if (!r.analysis.vr.defined)
        r.flags.push_back("A^U undefined (C singular or G_R, K_R <= 0)");
    r.seconds_total = seconds_since(t0);
    return r;
}

/// A Voigt matrix as nested JSON arrays (rows).
template <int D>
nlohmann::json matrix_json(const voigt_matrix<D, double>& c) {
    nlohmann::json rows = nlohmann::json::array();
    for (int m = 0; m < c.rows(); ++m) {
        nlohmann::json row = nlohmann::json::array();
        for (int n = 0; n < c.cols(); ++n)
            row.push_back(number(c(m, n)));
        rows.push_back(row);
    }
    return rows;
}

template <class V>
nlohmann::json vector_json(const V& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : v)
        a.push_back(number(double(e)));
    return a;
}

/// The outcome as JSON (the method and definition named in every record).
template <int D>
nlohmann::json to_json(const moduli_outcome<D>& r, const moduli_options& o) {
    nlohmann::json j = {{"method", to_string(r.method)},
                        {"method_description", describe(r.method)},
                        {"definition", to_string(r.def)},
                        {"definition_description", describe(r.def)},
                        {"convention", to_string(o.conv)},
                        {"A_U_definition", universal_index_definition(D)},
                        {"voigt_order", voigt_labels<D>()},
                        {"units", "eps / sigma_s^D"},
                        {"dimension", D},
                        {"N", r.n},
                        {"pressure", number(r.pressure)},
                        {"phi", number(r.phi)},
                        {"C", matrix_json<D>(r.C())},
                        {"C_energy", matrix_json<D>(r.C_energy)},
                        {"C_stress", matrix_json<D>(r.C_stress)},
                        {"eigenvalues", vector_json(r.eigenvalues())},
                        {"eigenvalues_energy", vector_json(r.eig_energy)},
                        {"eigenvalues_stress", vector_json(r.eig_stress)},
                        {"asymmetry_stress", number(r.asymmetry_stress)},
                        {"negative_eigenvalues", r.negative_eigenvalues},
                        {"anisotropy", to_json(r.analysis)},
                        {"A_G", number(r.analysis.a.A_G)},
                        {"A_C", number(r.analysis.a.A_C)},
                        {"A_U", number(r.analysis.vr.A_U)},
                        {"hessian_eigenvalues", vector_json(r.linear.hessian_eigenvalues)},
                        {"rattlers", r.linear.rattlers},
                        {"contacts", r.linear.contacts},
                        {"free_dof", r.linear.free_dof},
                        {"zero_pivots", r.linear.zero_pivots},
                        {"negative_pivots", r.linear.negative_pivots},
                        {"factorisation", r.linear.factorisation},
                        {"factorisation_note", r.linear.factorisation_note},
                        {"linear_response_ok", r.linear.ok},
                        {"linear_response_diagnosis", r.linear.diagnosis},
                        {"flags", r.flags},
                        {"ok", r.ok},
                        {"seconds", r.seconds},
                        {"seconds_total", r.seconds_total}};
    if (r.finite) {
        j["step"] = o.step;
        j["scheme"] = to_string(o.scheme);
        j["relaxation_tolerance"] = o.relax.tol;
        j["relaxations"] = r.finite->relaxations;
        j["relaxation_iterations"] = r.finite->iterations;
        j["worst_force"] = number(r.finite->worst_force);
        j["finite_strain_ok"] = r.finite->ok;
        j["finite_vs_linear"] = number(r.finite_vs_linear);
        j["seconds_linear_response"] = r.linear.seconds_total;
    }
    return j;
}

/// The human-readable report.
template <int D>
void print_moduli(const moduli_outcome<D>& r, const moduli_options& o) {
    const auto labels = voigt_labels<D>();
    std::printf("# method %s: %s\n", std::string(to_string(r.method)).c_str(), describe(r.method));
    if (r.finite)
        std::printf("#   step %.3e, %s differences, relaxation to max force %.1e (%ld "
                    "relaxations, %ld iterations, worst force %.3e)\n",
                    o.step, std::string(to_string(o.scheme)).c_str(), o.relax.tol,
                    r.finite->relaxations, r.finite->iterations, r.finite->worst_force);
    std::printf("# definition %s: %s\n", std::string(to_string(r.def)).c_str(), describe(r.def));
    std::printf("# %dD, N %ld, p %.6e, phi %.10f; units eps/sigma_s^%d\n", D, r.n, r.pressure,
                r.phi, D);
    std::printf("C (%s, Voigt", std::string(to_string(r.def)).c_str());
    for (const auto& l : labels)
        std::printf(" %s", l.c_str());
    std::printf(", engineering shears):\n");
    for (int m = 0; m < r.C().rows(); ++m) {
        std::printf("  %-3s", labels[std::size_t(m)].c_str());
        for (int n = 0; n < r.C().cols(); ++n)
            std::printf(" %14.7e", r.C()(m, n));
        std::printf("\n");
    }
    std::printf("eigenvalues of (C + C^T)/2:");
    for (int k = 0; k < r.eigenvalues().size(); ++k)
        std::printf(" %.7e", r.eigenvalues()[k]);
    std::printf("\nasymmetry |C^S - C^S^T|/|C^S| %.3e", r.asymmetry_stress);
    if (r.finite)
        std::printf("; |C_finite - C_linear|/|C_linear| %.3e", r.finite_vs_linear);
    std::printf("\nanisotropy (%s convention, of (C + C^T)/2): A_G %.6g  A_C %.6g  A^U %.6g  "
                "(A^U = %s)\n",
                std::string(to_string(o.conv)).c_str(), r.analysis.a.A_G, r.analysis.a.A_C,
                r.analysis.vr.A_U, universal_index_definition(D));
    std::printf("  G_DC %.6g  G_AC %.6g  B_DC %.6g  U_DC %.6g  U_AC %.6g\n", r.analysis.a.G_DC,
                r.analysis.a.G_AC, r.analysis.a.B_DC, r.analysis.a.U_DC, r.analysis.a.U_AC);
    std::printf("Hessian: smallest non-trivial eigenvalues");
    for (const double e : r.linear.hessian_eigenvalues)
        std::printf(" %.6e", e);
    std::printf("\n  rattlers %ld, contacts %ld, free dof %ld, zero pivots %ld, negative pivots "
                "%ld, factorisation %s\n",
                r.linear.rattlers, r.linear.contacts, r.linear.free_dof, r.linear.zero_pivots,
                r.linear.negative_pivots, r.linear.factorisation.c_str());
    if (!r.linear.factorisation_note.empty())
        std::printf("  (%s)\n", r.linear.factorisation_note.c_str());
    if (r.flags.empty())
        std::printf("flags: none\n");
    for (const auto& f : r.flags)
        std::printf("flag: %s\n", f.c_str());
    std::printf("time: %.3f s (%s), %.3f s total\n", r.seconds,
                std::string(to_string(r.method)).c_str(), r.seconds_total);
}

/// Name of the group that holds the moduli of one method, relative to the packing group.
inline std::string moduli_group(moduli_method m) {
    return "moduli/" + std::string(to_string(m));
}

/// Writes the outcome into `packing`/moduli/<method> (replacing an earlier one of that method).
template <int D>
void write_moduli(io::h5_group& packing, const moduli_outcome<D>& r, const moduli_options& o) {
    const std::string name = moduli_group(r.method);
    if (packing.exists(name))
        packing.remove(name);
    io::h5_group g = packing.create_group(name);
    g.write_dataset("C_energy", r.C_energy);
    g.write_dataset("C_stress", r.C_stress);
    g.write_dataset("eigenvalues_energy", r.eig_energy);
    g.write_dataset("eigenvalues_stress", r.eig_stress);
    g.write_dataset("hessian_eigenvalues", r.linear.hessian_eigenvalues);
    g.set_attribute("method", to_string(r.method));
    g.set_attribute("definition", to_string(r.def));
    g.set_attribute("convention", to_string(o.conv));
    g.set_attribute("granvox_version", version_string);
    g.set_attribute("pressure", r.pressure);
    g.set_attribute("phi", r.phi);
    g.set_attribute("A_G", r.analysis.a.A_G);
    g.set_attribute("A_C", r.analysis.a.A_C);
    g.set_attribute("A_U", r.analysis.vr.A_U);
    g.set_attribute("G_DC", r.analysis.a.G_DC);
    g.set_attribute("G_AC", r.analysis.a.G_AC);
    g.set_attribute("B_DC", r.analysis.a.B_DC);
    g.set_attribute("U_DC", r.analysis.a.U_DC);
    g.set_attribute("U_AC", r.analysis.a.U_AC);
    g.set_attribute("min_eigenvalue", r.eigenvalues()[0]);
    g.set_attribute("negative_eigenvalues", std::int64_t(r.negative_eigenvalues));
    g.set_attribute("asymmetry_stress", r.asymmetry_stress);
    g.set_attribute("rattlers", std::int64_t(r.linear.rattlers));
    g.set_attribute("contacts", std::int64_t(r.linear.contacts));
    g.set_attribute("free_dof", std::int64_t(r.linear.free_dof));
    g.set_attribute("zero_pivots", std::int64_t(r.linear.zero_pivots));
    g.set_attribute("negative_pivots", std::int64_t(r.linear.negative_pivots));
    g.set_attribute("factorisation", r.linear.factorisation);
    g.set_attribute("ok", std::int64_t(r.ok ? 1 : 0));
    std::string flags;
    for (const auto& f : r.flags)
        flags += (flags.empty() ? "" : "; ") + f;
    g.set_attribute("flags", flags);
    g.set_attribute("seconds", r.seconds);
    if (r.finite) {
        g.set_attribute("step", o.step);
        g.set_attribute("scheme", to_string(o.scheme));
        g.set_attribute("relaxation_tolerance", o.relax.tol);
        g.set_attribute("relaxations", std::int64_t(r.finite->relaxations));
        g.set_attribute("relaxation_iterations", std::int64_t(r.finite->iterations));
        g.set_attribute("worst_force", r.finite->worst_force);
        g.set_attribute("finite_vs_linear", r.finite_vs_linear);
    }
}

/// Modifies the existing HDF5 file `path` without risking it: copies it to `path.partial`, lets
/// `fill` change the copy, and renames the copy over the original. On any failure the copy is
/// removed and the original is untouched.
template <class Fill>
void update_h5_atomically(const std::string& path, Fill&& fill) {
    const std::filesystem::path target(path), tmp(path + ".partial");
    std::error_code ec;
    std::filesystem::copy_file(target, tmp, std::filesystem::copy_options::overwrite_existing, ec);
    if (ec)
        throw io::input_error(path, "cannot copy to " + tmp.string() + ": " + ec.message());
    try {
        io::h5_file f(tmp, io::file_mode::read_write);
        fill(f);
        f.close();
    } catch (...) {
        std::filesystem::remove(tmp, ec);
        throw;
    }
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw io::input_error(path, "cannot move " + tmp.string() + " into place: " + ec.message());
    }
}

} // namespace granvox::cli
