/// @file lbfgs.hpp  L-BFGS (Nocedal & Wright, Numerical Optimization, 2nd ed., Alg. 7.4 and 7.5)
/// with a strong Wolfe line search (Alg. 3.5 and 3.6, cubic interpolation, Eq. (3.59)).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "granvox/minimize/detail_state.hpp"
#include "granvox/minimize/objective.hpp"

namespace granvox::minimize {

/// Parameters of L-BFGS.
template <class T>
struct lbfgs_params {
    int history = 10;         ///< m: number of (s, y) pairs kept
    T c1 = T(1) / 10000;      ///< sufficient decrease: U(a) <= U(0) + c1 a U'(0)
    T c2 = T(9) / 10;         ///< curvature: |U'(a)| <= c2 |U'(0)|
    T first_step = T(1) / 10; ///< a steepest-descent step (first iteration, after a reset) first
                              ///< tries a = min(1, first_step / max_i |g_i|): no coordinate moves
                              ///< by more than first_step (grain units: a tenth of a diameter)
    int max_line_search = 40; ///< evaluations per line search before it counts as failed
    /// Round-off allowance in the energy comparisons of the line search, relative to |U(0)|.
    /// Near a minimum with U != 0 the energy changes of a step drop below the round-off of U long
    /// before max |g_i| reaches 1e-14; energies within energy_noise |U(0)| of each other then
    /// count as equal and the line search is decided by the (still accurate) derivatives, as in
    /// the approximate Wolfe conditions of Hager & Zhang (SIAM J. Optim. 16, 170 (2005)).
    /// Relative, so it is no floor. Raise it for energies that are small differences of large
    /// terms.
    T energy_noise = T(1024) * std::numeric_limits<T>::epsilon();
    /// Stop (stalled) after this many iterations in a row without a new lowest max |g_i| and
    /// without lowering the lowest energy by more than the round-off allowance; 0: never. At the
    /// round-off limit the relaxed line search can keep accepting steps forever.
    long max_stagnation = 1000;
    long max_iterations = 10'000'000; ///< cap on accepted steps
    T force_tol = T(1e-14);           ///< converged when max_i |dU/dx_i| <= force_tol
};

namespace detail {

template <class T>
void validate(const lbfgs_params<T>& q) {
    constexpr std::string_view who = "lbfgs";
    require(q.history >= 1, who, "history must be >= 1");
    require(q.c1 > 0 && q.c1 < q.c2 && q.c2 < 1, who, "need 0 < c1 < c2 < 1");
    require(q.first_step > 0 && std::isfinite(q.first_step), who,
            "first_step must be positive and finite");
    require(q.max_line_search >= 1, who, "max_line_search must be >= 1");
    require(q.energy_noise >= 0 && std::isfinite(q.energy_noise), who,
            "energy_noise must be >= 0 and finite");
    require(q.max_iterations >= 0 && q.max_stagnation >= 0, who,
            "max_iterations and max_stagnation must be >= 0");
    require(q.force_tol >= 0, who, "force_tol must be >= 0");
}

/// phi(a) = U(x + a d) and phi'(a) = g(x + a d).d at one step length.
template <class T>
struct line_point {
    T a, f, df;
};

enum class line_outcome {
    accepted,  ///< strong Wolfe conditions hold at the trial point (left in xt, gt)
    converged, ///< the trial point meets the force criterion (left in xt, gt)
    non_finite,
    failed,
};

struct line_report {
    line_outcome outcome;
    const char* why = ""; ///< reason of a failure (static string: nothing is allocated)
};

/// Minimizer of the cubic through (a, f, df) at lo and hi (N&W Eq. (3.59)), kept at least a
/// tenth of the interval away from both ends; bisection when the cubic has no minimizer. When
/// the energy difference is within round-off, the function values carry no information and the
/// secant of the derivatives is used instead (exact for a quadratic).
template <class T>
T interpolate(const line_point<T>& lo, const line_point<T>& hi, T noise) {
    using std::abs, std::sqrt, std::min, std::max, std::isfinite;
    const T w = hi.a - lo.a;
    T a;
    if (abs(hi.f - lo.f) <= noise) {
        const T ddf = hi.df - lo.df;
        a = (lo.df * hi.df < T(0) && ddf != T(0)) ? lo.a - lo.df * w / ddf : lo.a + w / 2;
    } else {
        const T d1 = lo.df + hi.df - T(3) * (lo.f - hi.f) / (lo.a - hi.a);
        const T disc = d1 * d1 - lo.df * hi.df;
        if (disc >= T(0)) {
            const T d2 = (w > T(0) ? T(1) : T(-1)) * sqrt(disc);
            a = hi.a - w * (hi.df + d2 - d1) / (hi.df - lo.df + T(2) * d2);
        } else {
            a = lo.a + w / 2;
        }
    }
    if (!isfinite(a))
        a = lo.a + w / 2;
    const T left = min(lo.a, hi.a) + abs(w) / 10, right = max(lo.a, hi.a) - abs(w) / 10;
    return min(max(a, left), right);
}

/// Strong Wolfe line search along d from the current state of st (N&W Alg. 3.5, with zoom =
/// Alg. 3.6), energies compared up to `noise`.
template <objective P>
line_report line_search(evaluated_state<P>& st, const dof_vector<typename P::scalar>& d,
                        typename P::scalar dphi0, typename P::scalar a_init,
                        const lbfgs_params<typename P::scalar>& prm) {
    using T = typename P::scalar;
    using std::abs, std::max;
    const T phi0 = st.current.energy;
    const T noise = prm.energy_noise * abs(phi0);
    const T curvature = -prm.c2 * dphi0; // |phi'(a)| <= curvature
    int left = prm.max_line_search;

    // Evaluates phi at a; returns false (with the outcome in out) when the search ends there.
    line_report out{line_outcome::failed};
    auto probe = [&](T a, line_point<T>& pt) {
        st.xt.noalias() = st.x + a * d;
        const auto e = st.evaluate_trial();
        --left;
        if (!e.finite) {
            out = {line_outcome::non_finite, "non-finite trial"};
            return false;
        }
        if (e.grad.max_abs <= prm.force_tol) {
            out = {line_outcome::converged};
            return false;
        }
        pt = {a, e.energy, st.gt.dot(d)};
        return true;
    };
    auto armijo = [&](const line_point<T>& pt) {
        return pt.f <= phi0 + prm.c1 * pt.a * dphi0 + noise;
    };

    // Alg. 3.6: lo satisfies sufficient decrease, has the lowest energy so far, and
    // lo.df (hi.a - lo.a) < 0.
    auto zoom = [&](line_point<T> lo, line_point<T> hi) -> line_report {
        constexpr T eps = std::numeric_limits<T>::epsilon();
        while (left > 0) {
            if (abs(hi.a - lo.a) <= T(4) * eps * max(abs(lo.a), abs(hi.a)))
                return {line_outcome::failed, "the bracketing interval shrank to round-off"};
            line_point<T> pt{};
            if (!probe(interpolate(lo, hi, noise), pt))
                return out;
            if (!armijo(pt) || pt.f > lo.f + noise) {
                hi = pt;
            } else {
                if (abs(pt.df) <= curvature)
                    return {line_outcome::accepted};
                if (pt.df * (hi.a - lo.a) >= T(0))
                    hi = lo;
                lo = pt;
            }
        }
        return {line_outcome::failed, "no step met the strong Wolfe conditions within "
                                      "max_line_search evaluations"};
    };

    // Alg. 3.5: expand until the minimum along d is bracketed or the conditions hold.
    line_point<T> prev{T(0), phi0, dphi0};
    T a = a_init;
    for (bool first = true; left > 0; first = false) {
        line_point<T> pt{};
        if (!probe(a, pt))
            return out;
        if (!armijo(pt) || (!first && pt.f > prev.f + noise))
            return zoom(prev, pt);
        if (abs(pt.df) <= curvature)
            return {line_outcome::accepted};
        if (pt.df >= T(0))
            return zoom(pt, prev);
        prev = pt;
        a *= T(4);
    }
    return {line_outcome::failed, "no step met the strong Wolfe conditions within "
                                  "max_line_search evaluations"};
}

} // namespace detail

/// L-BFGS, Nocedal & Wright Alg. 7.5: the direction d = -H g comes from the two-loop recursion
/// (Alg. 7.4) over the last m pairs s = x_{k+1} - x_k, y = g_{k+1} - g_k with H_0 = gamma I,
/// gamma = s.y / y.y of the newest pair (Eq. (7.20)); the step length satisfies the strong Wolfe
/// conditions U(a) <= U(0) + c1 a U'(0), |U'(a)| <= c2 |U'(0)| (energies up to the round-off
/// allowance energy_noise |U(0)|). A pair with s.y <= 0 is not stored. If the line search fails
/// (typically at round-off level near a minimum) the history is dropped and one steepest-descent
/// line search is tried; if that fails too the minimizer stops with status::stalled.
/// Convergence, max_i |g_i| <= force_tol, is checked at the start and at every evaluated point.
template <objective P>
result<typename P::scalar> lbfgs(P& p, dof_vector<typename P::scalar>& x,
                                 const lbfgs_params<typename P::scalar>& prm = {}) {
    using T = typename P::scalar;
    using std::min;
    detail::validate(prm);
    detail::check_size(p, x, "lbfgs");

    const Eigen::Index n = x.size();
    const int m = prm.history;
    detail::evaluated_state<P> st(p, x);
    Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> S(n, m), Y(n, m);
    dof_vector<T> rho(m), coef(m), d(n);

    if (auto done = st.start(prm.force_tol))
        return std::move(*done);

    int count = 0, head = 0; // pairs stored; slot of the next pair
    for (long it = 1; it <= prm.max_iterations; ++it) {
        const char* lbfgs_failure = nullptr;
        detail::line_report ls{detail::line_outcome::failed};
        for (;;) {
            T a_init = 1;
            if (count > 0) { // two-loop recursion, newest pair first
                d = st.g;
                for (int k = 0; k < count; ++k) {
                    const int j = (head - 1 - k + 2 * m) % m;
                    coef[j] = rho[j] * S.col(j).dot(d);
                    d.noalias() -= coef[j] * Y.col(j);
                }
                const int newest = (head - 1 + m) % m;
                d *= T(1) / (rho[newest] * Y.col(newest).squaredNorm());
                for (int k = count - 1; k >= 0; --k) {
                    const int j = (head - 1 - k + 2 * m) % m;
                    const T b = rho[j] * Y.col(j).dot(d);
                    d.noalias() += (coef[j] - b) * S.col(j);
                }
                d = -d;
            }
            T dphi0 = count > 0 ? st.g.dot(d) : T(0);
            if (!(dphi0 < T(0))) { // steepest descent: no history, or no descent direction
                count = 0;
                d = -st.g;
                dphi0 = -st.current.grad.norm * st.current.grad.norm;
                a_init = min(T(1), prm.first_step / st.current.grad.max_abs);
            }
            ls = detail::line_search(st, d, dphi0, a_init, prm);
            if (ls.outcome == detail::line_outcome::non_finite)
                return st.finish_non_finite(it);
            if (ls.outcome != detail::line_outcome::failed)
                break;
            if (count == 0) { // steepest descent failed: give up
                std::string why = "line search failed at iteration " + std::to_string(it) + " (";
                if (lbfgs_failure)
                    why += std::string("L-BFGS direction: ") + lbfgs_failure +
                           "; after a history reset, steepest descent: ";
                else
                    why += "steepest descent: ";
                return st.finish(status::stalled, it - 1,
                                 why + ls.why + "): max force " +
                                     detail::fmt(st.current.grad.max_abs) + ", energy " +
                                     detail::fmt(st.current.energy));
            }
            lbfgs_failure = ls.why;
            count = 0; // reset the history and retry with steepest descent
        }
        st.adopt();
        if (ls.outcome == detail::line_outcome::converged ||
            st.current.grad.max_abs <= prm.force_tol)
            return st.finish(status::converged, it);

        if (st.stalled(prm.max_stagnation, prm.energy_noise))
            return st.finish_stalled(it);

        // New pair: xt, gt now hold the previous point.
        S.col(head) = st.x - st.xt;
        Y.col(head) = st.g - st.gt;
        const T sy = S.col(head).dot(Y.col(head));
        if (sy > T(0)) {
            rho[head] = T(1) / sy;
            head = (head + 1) % m;
            count = min(count + 1, m);
        }
    }
    return st.finish(status::max_iterations, prm.max_iterations,
                     "max force " + detail::fmt(st.current.grad.max_abs) + " after " +
                         std::to_string(prm.max_iterations) + " iterations (energy " +
                         detail::fmt(st.current.energy) + ", " + std::to_string(count) +
                         " pairs in the history)");
}

/// L-BFGS as a minimizer policy.
struct lbfgs_policy {
    template <class T>
    using params = lbfgs_params<T>;
    static constexpr std::string_view name = "lbfgs";

    template <objective P>
    static result<typename P::scalar> minimize(P& p, dof_vector<typename P::scalar>& x,
                                               const params<typename P::scalar>& prm = {}) {
        return lbfgs(p, x, prm);
    }
};

} // namespace granvox::minimize
