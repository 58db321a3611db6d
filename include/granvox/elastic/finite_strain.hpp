/// @file finite_strain.hpp  The paper's protocol for the elastic tensor: apply each elementary
/// strain Gamma_m (Appendix B) of size gamma affinely to grains and boundary (cell, or every wall
/// vertex, held or free), relax the free degrees of freedom (grains and free vertices) with the
/// held ones fixed, and difference the measured response.
///
/// From every relaxed strained state F = I + Gamma_m^T it records the virial Sigma(F) of the
/// material terms and dW/dF = G1(F) F^-T of every term (G1(F) the strain gradient of the
/// deformed scene, the shape energy of flexible walls included: W is the relaxed total energy;
/// the factor F^-T refers it to the undeformed reference). Then, with Delta e_m = s_m gamma
/// (forward) or 2 s_m gamma (central),
///   C^S_mn = d sigma_n / d e_m ~ -(Sigma_n(+) - Sigma_n(0 or -)) / Delta e_m      (stress slope)
///   C^E_mn = (1/V) d (dW/dF : E_n) / d e_m                                       (energy)
/// i.e. both definitions of elastic/moduli.hpp by finite differences of first derivatives (a
/// difference of energies would lose everything to round-off at gamma = 1e-9).
#pragma once

#include <chrono>
#include <string>
#include <string_view>

#include <Eigen/Dense>

#include "granvox/core/clock.hpp"
#if defined(GRANVOX_COMPILED_INSTANCES)
// The compiled-instances mode only: the scenes whose instances are declared at the end (the top
// floor, granvox/instances.hpp); a program of the headers alone does not see the walls.
#include "granvox/instances.hpp"
#endif
#include "granvox/elastic/moduli.hpp"
#include "granvox/energy/term.hpp"
#include "granvox/minimize/choice.hpp"

namespace granvox::elastic {

/// Difference scheme of the finite-strain protocol.
enum class difference { forward, central };

inline constexpr enum_names<difference, 2> difference_names{
    "difference scheme", {{{difference::forward, "forward"}, {difference::central, "central"}}}};

inline std::string_view to_string(difference d) {
    return difference_names.name(d);
}

/// Parses "forward" or "central"; throws std::invalid_argument otherwise.
inline difference parse_difference(std::string_view s) {
    return difference_names.parse(s);
}

template <class T>
struct finite_strain_params {
    T gamma = T(1e-9);                       ///< strain step (paper: 1e-9)
    difference scheme = difference::forward; ///< forward: D(D+1)/2 relaxations; central: twice
    minimize::choice<T> relax;               ///< relaxation after each strain (overload below)
};

template <int D, class T>
struct finite_strain_result {
    voigt_matrix<D, T> C_energy, C_stress;
    long relaxations = 0;
    long iterations = 0; ///< minimiser iterations summed over the relaxations
    T worst_force = 0;   ///< largest final max force over the relaxations
    bool ok = true;      ///< every relaxation converged
    std::string diagnosis;
    double seconds = 0;

    const voigt_matrix<D, T>& C(definition d) const {
        return d == definition::energy ? C_energy : C_stress;
    }
};

/// The paper's finite-strain moduli of scene s at the relaxed state x. `relax(scene, x)` relaxes
/// the free degrees of freedom in place and returns a minimize::result.
template <class Scene, class Relax>
finite_strain_result<Scene::dim, typename Scene::scalar>
finite_strain(const Scene& s, const typename Scene::dof_vector& x,
              const finite_strain_params<typename Scene::scalar>& prm, Relax&& relax) {
    constexpr int D = Scene::dim;
    using T = typename Scene::scalar;
    const auto t0 = std::chrono::steady_clock::now();
    finite_strain_result<D, T> out;
    const T V0 = s.volume(x);

    struct response {
        mat<D, T> stress, dUdF;
    };
    auto measure = [&](Scene& sc, const typename Scene::dof_vector& y, const mat<D, T>& F) {
        // Named inverse: GCC 12 at -O1 flags the nested Transpose<Inverse> expression as
        // maybe-uninitialized (a false positive that -Werror turns into a failed CI build).
        const mat<D, T> F_inv = F.inverse();
        return response{sc.stress(y),
                        mat<D, T>(sc.strain_gradient(y, term_set::every) * F_inv.transpose())};
    };
    Scene s0 = s;
    const response base = measure(s0, x, mat<D, T>::Identity());

    auto strained = [&](int m, T g) {
        Scene sc = s;
        typename Scene::dof_vector y = x;
        const mat<D, T> F = mat<D, T>::Identity() + elementary_strain<D, T>(m, g).transpose();
        sc.deform(y, F);
        const auto res = relax(sc, y);
        ++out.relaxations;
        out.iterations += res.iterations;
        out.worst_force = std::max(out.worst_force, T(res.max_force));
        if (!res.converged()) {
            out.ok = false;
            out.diagnosis = "relaxation of strain " + std::to_string(m + 1) +
                            " did not converge: " + res.diagnosis;
        }
        return measure(sc, y, F);
    };

    for (int m = 0; m < voigt_size<D>; ++m) {
        const T sm = T(elementary_strain_sign<D>(m));
        const response plus = strained(m, prm.gamma);
        const response minus = prm.scheme == difference::central ? strained(m, -prm.gamma) : base;
        const T de = (prm.scheme == difference::central ? T(2) : T(1)) * sm * prm.gamma;
        for (int n = 0; n < voigt_size<D>; ++n) {
            const auto [a, b] = voigt<D>.pair[n];
            out.C_stress(m, n) = -(plus.stress(a, b) - minus.stress(a, b)) / de;
            const mat<D, T> en = strain_direction<D, T>(n);
            out.C_energy(m, n) = ((plus.dUdF - minus.dUdF).cwiseProduct(en)).sum() / (V0 * de);
        }
    }
    out.seconds = seconds_since(t0);
    return out;
}

/// The same, relaxing with the minimiser chosen in prm.relax.
template <class Scene>
finite_strain_result<Scene::dim, typename Scene::scalar>
finite_strain(const Scene& s, const typename Scene::dof_vector& x,
              const finite_strain_params<typename Scene::scalar>& prm) {
    return finite_strain(s, x, prm, minimize::relaxer(prm.relax));
}

} // namespace granvox::elastic

/// finite_strain with the chosen minimiser for scene S (instances.hpp).
#define GRANVOX_FINITE_STRAIN_INSTANCES(S)                                                         \
    GRANVOX_INSTANTIATE granvox::elastic::finite_strain_result<S::dim, S::scalar>                  \
    granvox::elastic::finite_strain<S>(                                                            \
        const S&, const S::dof_vector&,                                                            \
        const ::granvox::elastic::finite_strain_params<S::scalar>&);

#if defined(GRANVOX_COMPILED_INSTANCES) && !defined(GRANVOX_INSTANTIATE)
#define GRANVOX_INSTANTIATE extern template
GRANVOX_INSTANCE_SCENES(GRANVOX_FINITE_STRAIN_INSTANCES)
#undef GRANVOX_INSTANTIATE
#endif
