/// @file measurement.hpp  The moduli of one relaxed packing as granvox reports them: C by linear
/// response or by the paper's finite strains, both definitions, their spectra, the anisotropy of
/// C, the linear-response diagnostics and flags; and the one field table (core/fields.hpp) from
/// which every output of it (JSON, text, HDF5) is generated.
///
///   elastic::measure_params<double> mp;            // linear response, stress definition
///   const auto m = elastic::measure(scene, x, mp);
///   m.C(); m.report.a.A_G; m.flags;
///   io::write_fields(group, elastic::fields(m));  // granvox/io/fields.hpp
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "granvox/core/clock.hpp"
#include "granvox/core/enum_names.hpp"
#include "granvox/core/fields.hpp"
#if defined(GRANVOX_COMPILED_INSTANCES)
// The compiled-instances mode only: the scenes whose instances are declared at the end (the top
// floor, granvox/instances.hpp); a program of the headers alone does not see the walls.
#include "granvox/instances.hpp"
#endif
#include "granvox/elastic/finite_strain.hpp"
#include "granvox/elastic/linear_response.hpp"
#include "granvox/minimize/objective.hpp"
#include "granvox/tensor/report.hpp"
#include "granvox/version.hpp"

namespace granvox::elastic {

/// How C is computed.
enum class method {
    linear, ///< linear response, C = (1/V) (d2U/de de - Xi^T H^+ Xi)
    finite, ///< the paper's protocol: affine strain step, relaxation, difference of stresses
};

inline constexpr enum_names<method, 2> method_names{
    "method", {{{method::linear, "linear"}, {method::finite, "finite"}}}};

inline std::string_view to_string(method m) {
    return method_names.name(m);
}

/// What a description needs to know of the scene measured.
struct scene_traits {
    bool shape_energy = false; ///< a term that is not material (flexible walls' shape energy)
    bool free_vertices = false;
    bool translations = false; ///< removed exactly (a periodic cell, a free body)
    bool rotations = false;    ///< removed exactly (a free body)
    bool rattlers = true;      ///< contacts come and go, rattlers are taken out (not networks)

    template <class Scene>
    static scene_traits of(const Scene& s, bool remove_rattlers) {
        return {Scene::has_structure_terms, s.free_vertices() > 0, Scene::translation_invariant,
                Scene::rotation_invariant, Scene::has_contact_terms && remove_rattlers};
    }
};

/// One sentence on a method for this kind of scene, as outputs print it.
inline std::string describe(method m, const scene_traits& s) {
    const std::string rattlers = s.rattlers ? "rattlers" : "";
    const std::string removed =
        s.rotations      ? rattlers + (s.rattlers ? " and " : "") + "rigid motions removed"
        : s.translations ? rattlers + (s.rattlers ? " and " : "") + "translations removed"
        : s.rattlers     ? std::string("rattlers removed (the walls hold the rest)")
                         : std::string("nothing removed (the walls hold every point)");
    if (m == method::finite)
        return std::string("finite strain (paper protocol): affine step of grains and boundary, "
                           "relax grains") +
               (s.free_vertices ? " and free vertices" : "") +
               ", difference of the grains' stress (C^S) and of dW/dF (C^E)" +
               (s.shape_energy ? ", W the total energy, shape energy included" : "");
    if (!s.shape_energy)
        return "linear response, C = (1/V) (d2U/de de - Xi^T H^+ Xi), " + removed;
    return "linear response, every term relaxed: C^S from the grains' slope A - Xi^T H^+ "
           "(Xi + Xi_w), C^E = (1/V) ((A + A_w) - (Xi + Xi_w)^T H^+ (Xi + Xi_w)) of the total "
           "energy (A_w, Xi_w: the walls' shape energy), " +
           removed;
}

/// One sentence on a definition for this kind of scene, as outputs print it.
inline std::string describe(definition d, const scene_traits& s) {
    if (d == definition::stress)
        return std::string("stress slope C_mn = d sigma_n / d e_m of the grains' stress (the "
                           "paper's dSigma_n/dgamma_m with the strain sign; row m = strain, "
                           "column n = stress)") +
               (s.shape_energy ? "; the walls' shape energy is not in sigma" : "");
    return s.shape_energy
               ? "energy C_mn = (1/V) d2W/de_m de_n of the relaxed total energy W, the walls' "
                 "shape energy included (symmetric)"
               : "energy C_mn = (1/V) d2W/de_m de_n of the relaxed energy W (symmetric)";
}

/// What to measure and how.
template <class T>
struct measure_params {
    elastic::method method = method::linear;
    definition def = definition::stress; ///< the one C, eigenvalues and anisotropy refer to
    finite_strain_params<T> finite;      ///< method finite: step, scheme, relaxation
    convention conv = convention::paper; ///< of the anisotropy measures
    linear_response_params<T> linear;    ///< factorisation, Hessian eigenvalues
    /// Linear response (and the finite strain's first relaxations) hold at force balance only:
    /// a state whose max |dU/dx| exceeds this is flagged and not ok. 100 times the relaxation
    /// tolerance of the minimisers, 1e-14: a packing relaxed by granvox, or read back from its
    /// files, passes; one moved by round-off of a text format with fewer than 17 digits, or by
    /// hand, does not.
    T balance_tol = T(1e-12);
};

/// An eigenvalue of C counts as negative below -negative_eigenvalue_tol max |eigenvalue|.
inline constexpr double negative_eigenvalue_tol = 1e-12;

/// The moduli of one packing, measured by measure().
template <int D, class T>
struct measurement {
    measure_params<T> params;
    scene_traits scene; ///< what kind of scene was measured (for the descriptions)
    voigt_matrix<D, T> C_energy, C_stress; ///< by params.method
    linear_response_result<D, T> linear;   ///< always computed (Hessian, rattlers)
    std::optional<finite_strain_result<D, T>> finite;
    voigt_vector<D, T> eig_energy, eig_stress;                ///< of the symmetric parts, ascending
    tensor_report<T> report;                                  ///< of C(params.def), symmetrised
    T asymmetry_stress = 0;                                   ///< |C^S - C^S^T| / |C^S|
    long negative_eigenvalues = 0;                            ///< of C(params.def)
    T finite_vs_linear = std::numeric_limits<T>::quiet_NaN(); ///< |C_f - C_l| / |C_l|
    T pressure = 0, phi = 0;
    T max_force = 0; ///< max |dU/dx| of the state measured (force balance)
    long n = 0;
    std::vector<std::string> flags; ///< what went wrong or is unusual, one sentence each
    bool ok = true;                 ///< no step failed (a negative eigenvalue is not a failure)
    double seconds = 0;             ///< the method itself
    double seconds_total = 0;       ///< everything, the linear response of a finite run included

    const voigt_matrix<D, T>& C() const {
        return params.def == definition::energy ? C_energy : C_stress;
    }
    const voigt_vector<D, T>& eigenvalues() const {
        return params.def == definition::energy ? eig_energy : eig_stress;
    }
};

/// The moduli of the relaxed packing (s, x) by prm.method. Never throws on an unstable or
/// ill-conditioned packing: what went wrong is in flags and ok. A state with a non-finite
/// coordinate is not a packing (its pairs compare false, so it would look balanced and empty):
/// throws std::invalid_argument.
template <class Scene>
measurement<Scene::dim, typename Scene::scalar>
measure(Scene& s, const typename Scene::dof_vector& x,
        const measure_params<typename Scene::scalar>& prm) {
    constexpr int D = Scene::dim;
    using T = typename Scene::scalar;
    const auto t0 = std::chrono::steady_clock::now();
    s.check_size(x);
    for (Eigen::Index k = 0; k < x.size(); ++k) {
        using std::isfinite;
        if (!isfinite(x[k]))
            throw std::invalid_argument(
                "the state has a non-finite coordinate (" +
                (k < s.grain_dof()
                     ? "grain " + std::to_string(k / D)
                     : "free vertex coordinate " + std::to_string(k - s.grain_dof())) +
                "): no modulus tensor");
    }
    measurement<D, T> r;
    r.params = prm;
    r.scene = scene_traits::of(s, prm.linear.remove_rattlers);
    r.n = long(s.size());
    r.pressure = s.pressure(x);
    r.phi = s.packing_fraction(x);
    {
        typename Scene::dof_vector g(s.dof());
        s.energy_gradient(x, g);
        // The minimisers' own summary: a non-finite component makes max_force NaN (not ok).
        const auto sum = minimize::detail::summarize(g);
        r.max_force = sum.bad >= 0 ? std::numeric_limits<T>::quiet_NaN() : sum.max_abs;
        if (!(r.max_force <= prm.balance_tol)) { // NaN too
            char text[256];
            std::snprintf(text, sizeof text,
                          "off force balance: max |dU/dx| = %.3e > %.1e; C by linear response "
                          "holds at force balance only (relax the packing first)",
                          double(r.max_force), double(prm.balance_tol));
            r.ok = false;
            r.flags.push_back(text);
        }
    }

    r.linear = linear_response(s, x, prm.linear);
    if (!r.linear.ok) {
        r.ok = false;
        r.flags.push_back("linear response not ok: " + r.linear.diagnosis);
    }
    if (prm.method == method::linear) {
        r.C_energy = r.linear.C_energy;
        r.C_stress = r.linear.C_stress;
        r.seconds = r.linear.seconds_total;
    } else {
        r.finite = finite_strain(s, x, prm.finite);
        r.C_energy = r.finite->C_energy;
        r.C_stress = r.finite->C_stress;
        r.seconds = r.finite->seconds;
        if (!r.finite->ok) {
            r.ok = false;
            r.flags.push_back("finite strain not ok: " + r.finite->diagnosis);
        }
        const auto& cl = r.linear.C(prm.def);
        r.finite_vs_linear = relative_difference(r.C(), cl);
    }
    r.eig_energy = moduli_eigenvalues<D, T>(r.C_energy);
    r.eig_stress = moduli_eigenvalues<D, T>(r.C_stress);
    r.asymmetry_stress = asymmetry<D, T>(r.C_stress);
    r.report = analyse<D, T>(r.C(), prm.conv);

    const auto& ev = r.eigenvalues();
    const T scale = ev.cwiseAbs().maxCoeff();
    for (int k = 0; k < ev.size(); ++k)
        if (ev[k] < -T(negative_eigenvalue_tol) * scale)
            ++r.negative_eigenvalues;
    if (r.negative_eigenvalues > 0) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "C has %ld negative eigenvalue(s), min %.6e: boundary-stabilised / "
                      "unstable direction",
                      r.negative_eigenvalues, double(ev[0]));
        r.flags.push_back(text);
    }
    if (!r.report.a.A_G_defined)
        r.flags.push_back("A_G undefined (G_DC <= 0)");
    if (!r.report.a.A_C_defined)
        r.flags.push_back("A_C undefined (G_DC <= 0 or B_DC <= 0)");
    if (!r.report.vr.defined)
        r.flags.push_back("A^U undefined (C singular or G_R, K_R <= 0)");
    r.seconds_total = seconds_since(t0);
    return r;
}

/// The field table of a measurement: every output of it is generated from this list, in this
/// order (docs/FORMAT.md lists the fields). The finite-strain fields follow only for method
/// finite.
template <int D, class T>
std::vector<field> fields(const measurement<D, T>& r) {
    const auto& p = r.params;
    std::vector<field> t;
    field_writer w(t);
    std::vector<std::string> labels;
    for (int m = 0; m < voigt_size<D>; ++m)
        labels.push_back(voigt_label<D>(m));
    const auto& he = r.linear.hessian_eigenvalues;

    w.text("method", to_string(p.method));
    w.text("method_description", describe(p.method, r.scene));
    w.text("definition", to_string(p.def));
    w.text("definition_description", describe(p.def, r.scene));
    w.text("convention", to_string(p.conv));
    w.text("A_U_definition", universal_index_definition(D));
    w.texts("voigt_order", labels);
    w.text("units", "eps / sigma_s^D");
    w.text("granvox_version", version_string);
    w.count("dimension", D);
    w.count("N", r.n);
    w.number("pressure", r.pressure);
    w.number("phi", r.phi);
    w.number("max_force", r.max_force);
    w.number("balance_tolerance", p.balance_tol);
    w.matrix("C", r.C());
    w.matrix("C_energy", r.C_energy);
    w.matrix("C_stress", r.C_stress);
    w.vector("eigenvalues", r.eigenvalues());
    w.vector("eigenvalues_energy", r.eig_energy);
    w.vector("eigenvalues_stress", r.eig_stress);
    w.count("negative_eigenvalues", r.negative_eigenvalues);
    w.number("asymmetry_stress", r.asymmetry_stress);
    append_fields(t, r.report);
    w.vector("hessian_eigenvalues", Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>>(
                                        he.data(), Eigen::Index(he.size())));
    w.count("rattlers", r.linear.rattlers);
    w.count("contacts", r.linear.contacts);
    w.count("free_dof", r.linear.free_dof);
    w.count("zero_pivots", r.linear.zero_pivots);
    w.count("negative_pivots", r.linear.negative_pivots);
    w.text("factorisation", r.linear.factorisation);
    w.text("factorisation_note", r.linear.factorisation_note);
    w.flag("linear_response_ok", r.linear.ok);
    w.text("linear_response_diagnosis", r.linear.diagnosis);
    w.texts("flags", r.flags);
    w.flag("ok", r.ok);
    w.number("seconds", r.seconds);
    w.number("seconds_total", r.seconds_total);
    if (r.finite) {
        w.number("step", p.finite.gamma);
        w.text("scheme", to_string(p.finite.scheme));
        w.text("minimiser", minimize::method_names.name(p.finite.relax.which));
        w.number("relaxation_tolerance", p.finite.relax.force_tol);
        w.count("relaxations", r.finite->relaxations);
        w.count("relaxation_iterations", r.finite->iterations);
        w.number("worst_force", r.finite->worst_force);
        w.flag("finite_strain_ok", r.finite->ok);
        w.number("finite_vs_linear", r.finite_vs_linear);
        w.number("seconds_linear_response", r.linear.seconds_total);
    }
    return t;
}

} // namespace granvox::elastic

/// measure for scene S (instances.hpp).
#define GRANVOX_MEASUREMENT_INSTANCES(S)                                                           \
    GRANVOX_INSTANTIATE granvox::elastic::measurement<S::dim, S::scalar>                           \
    granvox::elastic::measure<S>(S&, const S::dof_vector&,                                         \
                                 const ::granvox::elastic::measure_params<S::scalar>&);

#if defined(GRANVOX_COMPILED_INSTANCES) && !defined(GRANVOX_INSTANTIATE)
#define GRANVOX_INSTANTIATE extern template
GRANVOX_INSTANCE_SCENES(GRANVOX_MEASUREMENT_INSTANCES)
#undef GRANVOX_INSTANTIATE
#endif
