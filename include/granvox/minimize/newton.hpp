/// @file newton.hpp  Damped Newton on the exact sparse Hessian: a Levenberg-Marquardt trust region
/// (Nocedal & Wright, Numerical Optimization, 2nd ed., Sec. 4.3 and 10.3; the damping update of
/// H. B. Nielsen, IMM-REP-1999-05) for objectives that also give d2U/dx dx.
///
/// Why a second-order minimiser: near jamming the Hessian of a small packing is nearly singular
/// (the softest modes of a voxel or a periodic cell of a few grains have curvature ~ p), and FIRE
/// crawls along them to 1e-14 (docs/BENCHMARKS.md, walls). With harmonic contacts the energy is
/// quadratic within one contact network, so one full Newton step lands on the minimum of that
/// network and the next one confirms it. Each iteration factorises H + mu I with Eigen's
/// SimplicialLDLT (linalg/factorisation.hpp, the factorisation of linear response), so the cost
/// is one sparse factorisation an iteration: the method for small scenes (a voxel: tens of
/// coordinates), not for 1e4 grains, where FIRE's steps are cheaper.
///
///   minimize::newton_params<double> prm;          // to max force 1e-14
///   const auto r = minimize::newton(scene, x, prm);
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Sparse>

#include "granvox/linalg/factorisation.hpp"
#include "granvox/minimize/detail_state.hpp"
#include "granvox/minimize/fire.hpp"
#include "granvox/minimize/objective.hpp"

namespace granvox::minimize {

/// An objective that also gives its Hessian d2U/dx dx (both triangles) at x.
template <class P>
concept hessian_objective = objective<P> &&
    requires(P& p, const dof_vector<typename P::scalar>& x) {
    { p.hessian(x) } -> std::convertible_to<Eigen::SparseMatrix<typename P::scalar>>;
};

/// Parameters of the damped Newton minimiser.
template <class T>
struct newton_params {
    /// No coordinate moves by more than max_step in one step (grain units: a fifth of a small
    /// diameter), so a step cannot jump a grain through a neighbour.
    T max_step = T(1) / 5;
    /// The smallest damping, relative to the largest diagonal entry of H: the shift that keeps
    /// H + mu I factorisable where H is singular (rattlers, rigid-body modes). A relative floor of
    /// 1e-10 costs a linear rate of mu / lambda per iteration on a mode of curvature lambda, and
    /// moves along an exact zero mode (a rigid translation) by the round-off of g over mu.
    T min_damping = T(1e-10);
    /// Round-off allowance of the energy comparisons, relative to |U| (as in L-BFGS): below it a
    /// predicted decrease carries no information and a step is accepted when it lowers max |g_i|.
    T energy_noise = T(1024) * std::numeric_limits<T>::epsilon();
    int max_retries = 60; ///< factorisations (tries) per iteration before the minimiser stalls
    /// Stop (stalled) after more than this many accepted steps in a row without a new lowest
    /// max |g_i| or lower energy; 0: never.
    long max_stagnation = 100;
    long max_iterations = 10'000'000; ///< cap on accepted steps
    T force_tol = T(1e-14);           ///< converged when max_i |dU/dx_i| <= force_tol
    /// When the Newton steps stall, finish with FIRE 2.0 (its default parameters, the same
    /// force_tol, at most polish_iterations steps) from where they stopped. They stall where the
    /// quadratic model fails at the resolution of x: a contact whose overlap is a few ulps of the
    /// coordinates, whose force no step of Newton's can lower; FIRE's dynamics need no model.
    bool polish = true;
    /// Cap on the FIRE steps of the polish. Where FIRE succeeds after a stall it needs a few
    /// thousand; where it does not, it would spend the whole budget at a floor of 1e-11 to 1e-9
    /// (seen in ~1 % of 3D voxel jammings at p = 1e-7, docs/BENCHMARKS.md), so the failure is
    /// reported after this many.
    long polish_iterations = 100'000;
};

namespace detail {

template <class T>
void validate(const newton_params<T>& q) {
    constexpr std::string_view who = "newton";
    using std::isfinite;
    require(q.max_step > 0 && isfinite(q.max_step), who, "max_step must be positive and finite");
    require(q.min_damping > 0 && q.min_damping < 1, who, "need 0 < min_damping < 1");
    require(q.energy_noise >= 0 && isfinite(q.energy_noise), who,
            "energy_noise must be >= 0 and finite");
    require(q.max_retries >= 1, who, "max_retries must be >= 1");
    require(q.max_iterations >= 0 && q.max_stagnation >= 0, who,
            "max_iterations and max_stagnation must be >= 0");
    require(q.force_tol >= 0, who, "force_tol must be >= 0");
    require(q.polish_iterations >= 0, who, "polish_iterations must be >= 0");
}

} // namespace detail

/// Damped Newton: at x solve (H + mu I) d = -g with mu >= min_damping max_i |H_ii| (raised until
/// the LDL^T has positive pivots, i.e. H + mu I is positive definite), cap max_i |d_i| at
/// max_step, and accept x + d when the energy decrease is at least 1e-4 of the decrease the
/// quadratic model predicts (or, when both are below the round-off allowance, when max |g_i|
/// decreases; for steps below 1e-6 max_step, the decrease may also be measured by the trapezoid
/// rule on the gradients, when max |g_i| decreases). The trust-region damping mu_tr follows the
/// gain ratio rho (Nielsen: mu_tr *= max(1/3, 1 - (2 rho - 1)^3) on acceptance; on rejection
/// mu_tr = max(nu mu, 1e-8 max_i |H_ii|) from the damping mu actually used, nu *= 2 up to 1024);
/// the positive-definiteness shift raises mu above mu_tr for the current iteration only. An
/// iteration is an accepted step; the Hessian is evaluated once per iteration, the energy and
/// gradient once per trial step, and a non-finite Hessian stops the steps at once. If the steps
/// stall, FIRE 2.0 finishes (newton_params::polish, at most min(polish_iterations, the
/// iterations left) steps) and the result sums both; if FIRE does not converge and ends with a
/// larger max force than the Newton steps, x goes back to where they stopped.
template <hessian_objective P>
result<typename P::scalar> newton(P& p, dof_vector<typename P::scalar>& x,
                                  const newton_params<typename P::scalar>& prm = {});

namespace detail {

/// The Newton steps of newton() (without the FIRE polish).
template <hessian_objective P>
result<typename P::scalar> newton_steps(P& p, dof_vector<typename P::scalar>& x,
                                        const newton_params<typename P::scalar>& prm) {
    using T = typename P::scalar;
    using std::abs, std::max;
    const Eigen::Index n = x.size();
    detail::evaluated_state<P> st(p, x);
    if (auto done = st.start(prm.force_tol))
        return std::move(*done);

    linalg::simplicial_factor<T> factor;
    // The pattern of the last analysed Hessian: its ordering and symbolic factorisation are
    // reused while the contact network (and so the pattern) stays the same.
    std::vector<typename Eigen::SparseMatrix<T>::StorageIndex> outer, inner;
    dof_vector<T> d(n), hd(n);
    T mu_trust = 0; // the damping the gain ratio asks for (relative to the scale of H)
    T nu = 2;
    for (long it = 1; it <= prm.max_iterations; ++it) {
        Eigen::SparseMatrix<T> H = p.hessian(st.x);
        H.makeCompressed(); // coeffs() below: the stored entries and nothing else
        if (!H.coeffs().allFinite())
            return st.finish(status::stalled, it - 1,
                             "non-finite Hessian at iteration " + std::to_string(it) +
                                 ": max force " + detail::fmt(st.current.grad.max_abs) +
                                 ", energy " + detail::fmt(st.current.energy));
        // The scale of H: its largest diagonal entry, else its largest entry; 1 only for H = 0
        // (then the damping is the absolute min_damping and the steps are capped gradient steps).
        T largest = H.nonZeros() > 0 ? T(H.diagonal().cwiseAbs().maxCoeff()) : T(0);
        if (!(largest > T(0)) && H.nonZeros() > 0)
            largest = H.coeffs().cwiseAbs().maxCoeff();
        const T scale = largest > T(0) ? largest : T(1);
        const T mu_min = prm.min_damping * scale;
        // (the factorisation reads H's lower triangle only)
        const auto* o = H.outerIndexPtr();
        const auto* in = H.innerIndexPtr();
        if (std::size_t(H.outerSize() + 1) != outer.size() ||
            std::size_t(H.nonZeros()) != inner.size() ||
            !std::equal(outer.begin(), outer.end(), o) ||
            !std::equal(inner.begin(), inner.end(), in)) {
            factor.analyse(H);
            outer.assign(o, o + H.outerSize() + 1);
            inner.assign(in, in + H.nonZeros());
        }
        // mu_tr is the damping the trust region asks for; mu >= mu_tr the one that also makes
        // H + mu I positive definite (an indefinite H raises it for this iteration only).
        T mu_tr = max(mu_trust * scale, mu_min);
        int tries = 0;
        bool reset = false; // the damping went back to mu_min once after a step below resolution
        auto stalled = [&](T mu, const std::string& why) {
            return st.finish(status::stalled, it - 1,
                             why + " at iteration " + std::to_string(it) + ": max force " +
                                 detail::fmt(st.current.grad.max_abs) + ", energy " +
                                 detail::fmt(st.current.energy) + ", last damping tried " +
                                 detail::fmt(mu / scale));
        };
        for (bool accepted = false; !accepted;) {
            T mu = mu_tr, tried = mu_tr;
            for (;;) { // positive definite H + mu I: every pivot of its LDL^T positive
                if (++tries > prm.max_retries)
                    return stalled(tried, "no acceptable step after " +
                                              std::to_string(prm.max_retries) + " tries");
                tried = mu;
                if (factor.factorise(H, mu) && (factor.pivots().array() > T(0)).all()) {
                    d = -factor.solve(st.g);
                    if (d.allFinite())
                        break;
                }
                mu *= T(10);
            }
            T longest = d.template lpNorm<Eigen::Infinity>();
            if (longest > prm.max_step) {
                d *= prm.max_step / longest;
                longest = prm.max_step;
            }
            hd.noalias() = H.template selfadjointView<Eigen::Lower>() * d; // the matrix factorised
            const T predicted = -(st.g.dot(d) + d.dot(hd) / T(2));
            st.xt = st.x + d;
            if (st.xt == st.x) { // below the resolution of x: once the smallest damping, then stop
                if (reset || mu_tr <= mu_min)
                    return stalled(mu, "the step is below the resolution of x");
                reset = true;
                mu_tr = mu_min;
                nu = 2;
                continue;
            }
            const auto e = st.evaluate_trial();
            if (!e.finite)
                return st.finish_non_finite(it);
            const T actual = st.current.energy - e.energy;
            const T noise = prm.energy_noise * max(abs(st.current.energy), abs(e.energy));
            const bool lower_force = e.grad.max_abs < st.current.grad.max_abs;
            T rho = 0;
            if (predicted <= noise && abs(actual) <= noise) { // below round-off: ask the forces
                accepted = lower_force;
                rho = T(1);
            } else {
                rho = predicted > T(0) ? actual / predicted : T(-1);
                accepted = rho > T(1e-4);
                // A tiny step: the energy of a packing is a sum of squared overlaps, each a small
                // difference of O(1) coordinates, so its round-off (~eps sum_c f_c r_c) can be
                // far above energy_noise |U|. The trapezoid rule on the (accurate) gradients,
                // -(g + g_t).d / 2, is exact for a quadratic and decides instead.
                if (!accepted && longest <= prm.max_step * T(1e-6) && lower_force &&
                    predicted > T(0)) {
                    const T trapezoid = -(st.g + st.gt).dot(d) / T(2);
                    rho = trapezoid / predicted;
                    accepted = rho > T(1e-4);
                }
            }
            if (accepted) {
                const T c = T(2) * rho - T(1);
                mu_trust = mu_tr * max(T(1) / T(3), T(1) - c * c * c) / scale;
                if (mu_trust * scale < mu_min)
                    mu_trust = 0;
                nu = 2;
            } else {
                mu_tr = max(mu * nu, scale * T(1e-8));
                nu = std::min(nu * T(2), T(1024));
            }
        }
        st.adopt();
        if (st.current.grad.max_abs <= prm.force_tol)
            return st.finish(status::converged, it);
        if (st.stalled(prm.max_stagnation, prm.energy_noise))
            return st.finish_stalled(it);
    }
    return st.finish(status::max_iterations, prm.max_iterations,
                     "max force " + detail::fmt(st.current.grad.max_abs) + " after " +
                         std::to_string(prm.max_iterations) + " iterations (energy " +
                         detail::fmt(st.current.energy) + ", damping " + detail::fmt(mu_trust) +
                         ")");
}

} // namespace detail

template <hessian_objective P>
result<typename P::scalar> newton(P& p, dof_vector<typename P::scalar>& x,
                                  const newton_params<typename P::scalar>& prm) {
    detail::validate(prm);
    detail::check_size(p, x, "newton");
    auto r = detail::newton_steps(p, x, prm);
    const long budget = std::min(prm.max_iterations - r.iterations, prm.polish_iterations);
    if (r.stat != status::stalled || !prm.polish || budget <= 0)
        return r;
    fire2_params<typename P::scalar> f;
    f.force_tol = prm.force_tol;
    f.max_iterations = budget;
    const dof_vector<typename P::scalar> x_newton = x;
    const auto polished = fire2(p, x, f);
    auto out = polished;
    out.iterations += r.iterations;
    out.evaluations += r.evaluations;
    if (!polished.converged()) {
        out.diagnosis = "Newton: " + r.diagnosis + "; then FIRE 2.0: " + polished.diagnosis;
        // FIRE's inertia can leave a nearly flat landscape with larger forces than it found:
        // then x is where the Newton steps stopped.
        if (!(polished.max_force <= r.max_force)) {
            x = x_newton;
            out.energy = r.energy;
            out.max_force = r.max_force;
            out.diagnosis += "; x is back where the Newton steps stopped (lower max force)";
        }
    }
    return out;
}

/// Damped Newton as a minimizer policy (for objectives with a Hessian).
struct newton_policy {
    template <class T>
    using params = newton_params<T>;
    static constexpr std::string_view name = "newton";

    template <hessian_objective P>
    static result<typename P::scalar> minimize(P& p, dof_vector<typename P::scalar>& x,
                                               const params<typename P::scalar>& prm = {}) {
        return newton(p, x, prm);
    }
};

} // namespace granvox::minimize
