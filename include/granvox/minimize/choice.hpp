/// @file choice.hpp  A minimiser chosen at run time: one name table generated from the minimiser
/// policies and one dispatch, used by the CLI, jamming and the finite-strain protocol.
///
///   minimize::choice<double> c;                        // FIRE 2.0 to max force 1e-14
///   c.which = minimize::method_names.parse("lbfgs");   // what --minimizer accepts
///   const auto r = minimize::run(scene, x, c);
#pragma once

#include <cstddef>
#include <string>
#include <tuple>
#include <utility>

#include "granvox/core/enum_names.hpp"
#if defined(GRANVOX_COMPILED_INSTANCES)
// The compiled-instances mode only: the scenes whose instances are declared at the end (the top
// floor, granvox/instances.hpp); a program of the headers alone does not see the walls.
#include "granvox/instances.hpp"
#endif
#include "granvox/minimize/fire.hpp"
#include "granvox/minimize/lbfgs.hpp"
#include "granvox/minimize/newton.hpp"
#include "granvox/minimize/objective.hpp"

namespace granvox::minimize {

/// The minimisers granvox ships, as policies; `method` names them in this order.
using policies = std::tuple<fire2_policy, fire_original_policy, lbfgs_policy, newton_policy>;

/// Which of `policies`: method(k) is the k-th.
enum class method { fire2, fire, lbfgs, newton };

namespace detail {

template <std::size_t... K>
constexpr auto make_method_names(std::index_sequence<K...>) {
    return enum_names<method, sizeof...(K)>{
        "minimiser", {{{method(K), std::tuple_element_t<K, policies>::name}...}}};
}

} // namespace detail

/// The names of the minimisers: each policy's own `name` ("fire2", "fire", "lbfgs", "newton").
inline constexpr auto method_names =
    detail::make_method_names(std::make_index_sequence<std::tuple_size_v<policies>>{});

static_assert(method_names.name(method::fire2) == "fire2" &&
                  method_names.name(method::fire) == "fire" &&
                  method_names.name(method::lbfgs) == "lbfgs" &&
                  method_names.name(method::newton) == "newton",
              "method must list the policies in their order");

/// A minimiser and the settings every minimiser shares; the rest of its parameters keep their
/// defaults.
template <class T>
struct choice {
    method which = method::fire2;
    T force_tol = T(1e-14);           ///< converged when max_i |dU/dx_i| <= force_tol
    long max_iterations = 10'000'000; ///< cap on steps
    T dt0 = T(1) / 20;                ///< initial time step of the FIRE variants (not L-BFGS)

    /// The parameter struct of policy M from these settings.
    template <class M>
    typename M::template params<T> params() const {
        typename M::template params<T> p;
        p.force_tol = force_tol;
        p.max_iterations = max_iterations;
        if constexpr (requires { p.dt0; })
            p.dt0 = dt0;
        return p;
    }
};

/// Runs the chosen minimiser on p from x (x is updated in place).
template <objective P>
result<typename P::scalar> run(P& p, dof_vector<typename P::scalar>& x,
                               const choice<typename P::scalar>& c) {
    // One policy; a minimiser that needs more than the objective offers (newton: a Hessian)
    // is refused at run time, so that run() compiles for every objective.
    auto one = [&]<class M>(M*) {
        if constexpr (requires { M::minimize(p, x, c.template params<M>()); })
            return M::minimize(p, x, c.template params<M>());
        else {
            detail::require(false, "minimize::run",
                            std::string(M::name) + " needs an objective with a Hessian");
            return result<typename P::scalar>{};
        }
    };
    return [&]<std::size_t... K>(std::index_sequence<K...>) {
        result<typename P::scalar> r;
        const bool found =
            ((std::size_t(c.which) == K
                  ? (r = one(static_cast<std::tuple_element_t<K, policies>*>(nullptr)), true)
                  : false) ||
             ...);
        detail::require(found, "minimize::run", "unknown minimiser");
        return r;
    }
    (std::make_index_sequence<std::tuple_size_v<policies>>{});
}

/// The chosen minimiser as the callable relax(scene, x) that jam() and finite_strain() take.
template <class T>
auto relaxer(const choice<T>& c) {
    return [c](auto& scene, auto& x) { return run(scene, x, c); };
}

} // namespace granvox::minimize

/// The minimisers and their dispatch for scene S (instances.hpp).
#define GRANVOX_MINIMIZE_INSTANCES(S)                                                              \
    GRANVOX_INSTANTIATE granvox::minimize::result<S::scalar> granvox::minimize::fire2<S>(          \
        S&, ::granvox::minimize::dof_vector<S::scalar>&,                                           \
        const ::granvox::minimize::fire2_params<S::scalar>&);                                      \
    GRANVOX_INSTANTIATE granvox::minimize::result<S::scalar> granvox::minimize::fire_original<S>(  \
        S&, ::granvox::minimize::dof_vector<S::scalar>&,                                           \
        const ::granvox::minimize::fire_params<S::scalar>&);                                       \
    GRANVOX_INSTANTIATE granvox::minimize::result<S::scalar> granvox::minimize::lbfgs<S>(          \
        S&, ::granvox::minimize::dof_vector<S::scalar>&,                                           \
        const ::granvox::minimize::lbfgs_params<S::scalar>&);                                      \
    GRANVOX_INSTANTIATE granvox::minimize::result<S::scalar> granvox::minimize::newton<S>(         \
        S&, ::granvox::minimize::dof_vector<S::scalar>&,                                           \
        const ::granvox::minimize::newton_params<S::scalar>&);                                     \
    GRANVOX_INSTANTIATE granvox::minimize::result<S::scalar> granvox::minimize::run<S>(            \
        S&, ::granvox::minimize::dof_vector<S::scalar>&,                                           \
        const ::granvox::minimize::choice<S::scalar>&);

#if defined(GRANVOX_COMPILED_INSTANCES) && !defined(GRANVOX_INSTANTIATE)
#define GRANVOX_INSTANTIATE extern template
GRANVOX_INSTANCE_SCENES(GRANVOX_MINIMIZE_INSTANCES)
#undef GRANVOX_INSTANTIATE
#endif
