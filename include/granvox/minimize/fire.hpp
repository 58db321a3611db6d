/// @file fire.hpp  FIRE 2.0 (Guenole et al., Comput. Mater. Sci. 175, 109584 (2020), Algorithm 2,
/// semi-implicit Euler) and the original FIRE (Bitzek et al., PRL 97, 170201 (2006)), unit masses.
///
/// Both are damped inertial dynamics on U(x): the velocity is mixed towards the force,
/// v <- (1 - alpha) v + alpha |v| F/|F|, F = -dU/dx, the time step grows while the power
/// P = F.v stays positive and the motion is stopped (v = 0) as soon as P <= 0. One gradient
/// evaluation per step; after setup the loop allocates nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "granvox/minimize/detail_state.hpp"
#include "granvox/minimize/objective.hpp"

namespace granvox::minimize {

/// Parameters of FIRE 2.0; the defaults are the paper's (Table 1). Times are in the units of the
/// objective with unit masses: in grain units (diameter, contact stiffness, grain mass 1) the
/// stable time step is O(1): semi-implicit Euler is stable for dt < 2 / sqrt(lambda_max of the
/// Hessian), and jammed bidisperse packings have lambda_max ~ 4.7 (2D) and 5.7 (3D), i.e.
/// dt < 0.84. dt0 = 0.05 keeps dt_max = 10 dt0 = 0.5 below that; with dt0 = 0.1 FIRE keeps
/// overshooting at dt_max = 1 and needs 5-40x more steps (docs/bench_lammps_notes.md).
template <class T>
struct fire2_params {
    T dt0 = T(1) / 20;           ///< initial time step
    T dt_max_ratio = 10;         ///< dt_max = dt_max_ratio dt0
    T dt_min_ratio = T(2) / 100; ///< dt_min = dt_min_ratio dt0
    long N_delay = 20;           ///< P > 0 steps before dt may grow; steps of the initial delay
    T f_inc = T(11) / 10;        ///< dt <- min(dt f_inc, dt_max) after N_delay steps with P > 0
    T f_dec = T(1) / 2;          ///< dt <- max(dt f_dec, dt_min) when P <= 0
    T alpha0 = T(1) / 4;         ///< initial mixing, restored when P <= 0
    T f_alpha = T(99) / 100;     ///< alpha <- alpha f_alpha together with a dt increase
    long N_P_negative_max =
        2000;                  ///< stop (stalled) after this many P <= 0 steps in a row; 0: never
    bool initial_delay = true; ///< no dt decrease / alpha reset in the first N_delay steps
    /// The stall test (not in the paper): stop (stalled) after more than this many steps in a
    /// row without a new lowest max |g_i| and without an energy decrease beyond energy_noise |U|,
    /// e.g. when round-off keeps max |g_i| above force_tol; 0: never. FIRE's max force is not
    /// monotone: the longest such run in healthy jammings is measured in docs/BENCHMARKS.md
    /// ("Stall test"), and the window is far above it. It grows with the system near jamming,
    /// so the window is max(max_stagnation, stagnation_per_dof * dof).
    long max_stagnation = 50'000;
    long stagnation_per_dof = 10; ///< see max_stagnation
    /// Round-off allowance of the stall test's energy comparison, relative to |U| (as L-BFGS).
    T energy_noise = T(1024) * std::numeric_limits<T>::epsilon();
    long max_iterations = 10'000'000; ///< cap on MD steps (= gradient evaluations - 1)
    T force_tol = T(1e-14);           ///< converged when max_i |dU/dx_i| <= force_tol
};

/// Parameters of the original FIRE; the defaults are those of Bitzek et al. (2006).
template <class T>
struct fire_params {
    T dt0 = T(1) / 20;            ///< initial time step (see fire2_params::dt0)
    T dt_max_ratio = 10;          ///< dt_max = dt_max_ratio dt0
    long N_min = 5;               ///< P > 0 steps before dt may grow
    T f_inc = T(11) / 10;         ///< dt <- min(dt f_inc, dt_max)
    T f_dec = T(1) / 2;           ///< dt <- dt f_dec when P <= 0
    T alpha_start = T(1) / 10;    ///< initial mixing, restored when P <= 0
    T f_alpha = T(99) / 100;      ///< alpha <- alpha f_alpha together with a dt increase
    long max_stagnation = 50'000; ///< as fire2_params::max_stagnation (not in the paper)
    long stagnation_per_dof = 10; ///< as fire2_params::stagnation_per_dof
    T energy_noise = T(1024) * std::numeric_limits<T>::epsilon(); ///< as fire2_params
    long max_iterations = 10'000'000;                             ///< cap on MD steps
    T force_tol = T(1e-14); ///< converged when max_i |dU/dx_i| <= force_tol
};

namespace detail {

template <class T>
void validate(const fire2_params<T>& q) {
    constexpr std::string_view who = "fire2";
    require(q.dt0 > 0 && std::isfinite(q.dt0), who, "dt0 must be positive and finite");
    require(q.dt_min_ratio > 0 && q.dt_min_ratio <= 1 && q.dt_max_ratio >= 1 &&
                std::isfinite(q.dt_max_ratio),
            who, "need 0 < dt_min_ratio <= 1 <= dt_max_ratio < inf");
    require(q.N_delay >= 0 && q.N_P_negative_max >= 0 && q.max_iterations >= 0 &&
                q.max_stagnation >= 0 && q.stagnation_per_dof >= 0,
            who,
            "N_delay, N_P_negative_max, max_stagnation, stagnation_per_dof and max_iterations "
            "must be >= 0");
    require(q.f_inc >= 1 && q.f_dec > 0 && q.f_dec <= 1, who, "need f_inc >= 1, 0 < f_dec <= 1");
    require(q.alpha0 >= 0 && q.alpha0 <= 1 && q.f_alpha > 0 && q.f_alpha <= 1, who,
            "need 0 <= alpha0 <= 1, 0 < f_alpha <= 1");
    require(q.energy_noise >= 0 && std::isfinite(q.energy_noise), who,
            "energy_noise must be >= 0 and finite");
    require(q.force_tol >= 0, who, "force_tol must be >= 0");
}

template <class T>
void validate(const fire_params<T>& q) {
    constexpr std::string_view who = "fire";
    require(q.dt0 > 0 && std::isfinite(q.dt0), who, "dt0 must be positive and finite");
    require(q.dt_max_ratio >= 1 && std::isfinite(q.dt_max_ratio), who, "need dt_max_ratio >= 1");
    require(q.N_min >= 0 && q.max_iterations >= 0 && q.max_stagnation >= 0 &&
                q.stagnation_per_dof >= 0,
            who, "N_min, max_stagnation, stagnation_per_dof and max_iterations must be >= 0");
    require(q.f_inc >= 1 && q.f_dec > 0 && q.f_dec < 1, who, "need f_inc >= 1, 0 < f_dec < 1");
    require(q.alpha_start >= 0 && q.alpha_start <= 1 && q.f_alpha > 0 && q.f_alpha <= 1, who,
            "need 0 <= alpha_start <= 1, 0 < f_alpha <= 1");
    require(q.energy_noise >= 0 && std::isfinite(q.energy_noise), who,
            "energy_noise must be >= 0 and finite");
    require(q.force_tol >= 0, who, "force_tol must be >= 0");
}

/// The FIRE mixing v <- (1 - alpha) v + alpha |v| F/|F| with F = -g and |F| = gnorm.
///
/// The mixing term is skipped only when |F| == 0 exactly (then there is no direction to mix
/// towards, and the step is x += dt v with v from the kick). There is deliberately NO absolute
/// floor such as |F| > 1e-10 or |F| > epsilon: below such a floor FIRE silently degrades into
/// plain damped dynamics, which is what keeps many implementations from reaching the 1e-14 force
/// criterion. |v| |F|^-1 is a ratio, so the update is invariant under a rescaling of U.
template <class T>
void mix(dof_vector<T>& v, const dof_vector<T>& g, T gnorm, T alpha) {
    if (gnorm == T(0))
        return;
    const T vnorm = v.norm();
    v = (T(1) - alpha) * v - (alpha * vnorm / gnorm) * g;
}

/// "max force 3.2e-09 after 100000 iterations (dt ..., alpha ..., last uphill step ...)".
template <class T>
std::string fire_cap_diagnosis(T max_force, long iterations, T dt, T alpha, long last_uphill) {
    return "max force " + fmt(max_force) + " after " + std::to_string(iterations) +
           " iterations (dt " + fmt(dt) + ", alpha " + fmt(alpha) +
           (last_uphill > 0 ? ", last uphill step at iteration " + std::to_string(last_uphill)
                            : std::string(", no uphill step")) +
           ")";
}

/// One FIRE 2.0 step of the velocity and position in a single pass over the vectors, with
/// F = -g, |F| = gnorm, P = F.v = power and |v|^2 = vv before the step:
///
///     if uphill:  xt = x - dt v / 2,  v = 0                 (half step back)
///     v = v + dt F                                          (kick)
///     v = (1 - alpha) v + alpha |v| F/|F|   (mixing, skipped when |F| = 0; see mix())
///     xt = (uphill ? xt : x) + dt v                         (drift)
///
/// |v| after the kick follows from the scalars, |v + dt F|^2 = |v|^2 + 2 dt P + dt^2 |F|^2, all
/// three terms >= 0 when the step is not uphill (P > 0) and only the last one when it is (v =
/// 0), so there is no cancellation. Returns |v|^2 after the step.
template <class T>
T kick_mix_drift(dof_vector<T>& v, const dof_vector<T>& x, const dof_vector<T>& g,
                 dof_vector<T>& xt, T dt, T alpha, T power, T vv, T gnorm, bool uphill) {
    using std::sqrt, std::max;
    const T vk2 =
        uphill ? dt * dt * (gnorm * gnorm) : vv + T(2) * dt * power + dt * dt * (gnorm * gnorm);
    // v_new = a (v - dt g) - b g
    const T a = gnorm == T(0) ? T(1) : T(1) - alpha;
    const T b = gnorm == T(0) ? T(0) : alpha * sqrt(max(T(0), vk2)) / gnorm;
    const T half = dt / T(2);
    const Eigen::Index n = v.size();
    T* vp = v.data();
    T* xtp = xt.data();
    const T* xp = x.data();
    const T* gp = g.data();
    T s[4] = {0, 0, 0, 0}; // four partial sums of |v|^2 (independent dependency chains)
    Eigen::Index i = 0;
    // Always inlined: left to the heuristics, GCC 12 kept it an out-of-line call in some
    // translation units and not in others (8 % of a FIRE step, docs/BENCHMARKS.md).
    auto one = [&](Eigen::Index k, T & acc) __attribute__((always_inline)) {
        const T vo = uphill ? T(0) : vp[k];
        const T vn = a * (vo - dt * gp[k]) - b * gp[k];
        const T base = uphill ? xp[k] - half * vp[k] : xp[k];
        vp[k] = vn;
        xtp[k] = base + dt * vn;
        acc += vn * vn;
    };
    for (; i + 4 <= n; i += 4) {
        one(i, s[0]);
        one(i + 1, s[1]);
        one(i + 2, s[2]);
        one(i + 3, s[3]);
    }
    for (; i < n; ++i)
        one(i, s[0]);
    return (s[0] + s[1]) + (s[2] + s[3]);
}

/// The end of every FIRE step, shared by fire2 and fire_original: evaluates the trial point st.xt,
/// adopts it when finite and tests convergence (max_i |g_i| <= force_tol) and the stall test.
/// Returns the result to stop with, or nothing to go on with the next step.
template <objective P, class Params, class T = typename P::scalar>
std::optional<result<T>> end_step(evaluated_state<P>& st, long i, const Params& prm) {
    if (!st.evaluate_trial().finite)
        return st.finish_non_finite(i);
    st.adopt();
    if (st.current.grad.max_abs <= prm.force_tol)
        return st.finish(status::converged, i);
    // The window: max_stagnation, widened with the degrees of freedom (0 turns the test off).
    const long window =
        prm.max_stagnation == 0
            ? 0
            : std::max(prm.max_stagnation, prm.stagnation_per_dof * static_cast<long>(st.x.size()));
    if (st.stalled(window, prm.energy_noise))
        return st.finish_stalled(i);
    return std::nullopt;
}

} // namespace detail

/// FIRE 2.0, Guenole et al. (2020), Algorithm 2 with the semi-implicit Euler integrator and
/// unit masses. Each step i = 1, 2, ... (F = -g at the current x):
///
///     P = F.v
///     if P > 0:  N_P+ += 1, N_P- = 0;
///                if N_P+ > N_delay:  dt = min(dt f_inc, dt_max),  alpha = alpha f_alpha
///     else:      N_P+ = 0, N_P- += 1;  if N_P- > N_P_negative_max: stop (stalled)
///                unless (initial_delay and i <= N_delay):  dt = max(dt f_dec, dt_min),
///                                                          alpha = alpha0
///                x = x - dt v / 2   (half step back, with the new dt),   v = 0
///     v = v + dt F                                            (semi-implicit Euler kick)
///     v = (1 - alpha) v + alpha |v| F/|F|                     (mixing, after the kick)
///     x = x + dt v,  evaluate U(x), g(x)                      (drift)
///
/// The first step has v = 0, hence P = 0: it takes the P <= 0 branch inside the initial delay.
/// Details where implementations differ, as chosen here:
/// - the kick after a half step back uses the force evaluated before it, so there is exactly one
///   evaluation per step (LAMMPS min_fire and ASE FIRE2 re-evaluate at the retracted position);
/// - N_P- counts consecutive P <= 0 steps (reset when P > 0, as in LAMMPS);
/// - dt = max(dt f_dec, dt_min) (as ASE; LAMMPS shrinks only if dt f_dec >= dt_min);
/// - the initial delay covers steps 1..N_delay (LAMMPS: 1..N_delay-1);
/// - |v| in the mixing is taken after the kick (as ASE; LAMMPS uses |v| before it).
/// Convergence, max_i |g_i| <= force_tol, is checked before the first step and after every
/// evaluation. On a non-finite energy or gradient the minimizer stops with status::non_finite
/// and x at the last finite state.
template <objective P>
result<typename P::scalar> fire2(P& p, dof_vector<typename P::scalar>& x,
                                 const fire2_params<typename P::scalar>& prm = {}) {
    using T = typename P::scalar;
    using std::min, std::max;
    detail::validate(prm);
    detail::check_size(p, x, "fire2");

    detail::evaluated_state<P> st(p, x);
    dof_vector<T> v = dof_vector<T>::Zero(x.size());
    if (auto done = st.start(prm.force_tol))
        return std::move(*done);

    const T dt_max = prm.dt_max_ratio * prm.dt0, dt_min = prm.dt_min_ratio * prm.dt0;
    T dt = prm.dt0, alpha = prm.alpha0;
    T vv = 0; // |v|^2
    long n_positive = 0, n_negative = 0, last_uphill = 0;
    for (long i = 1; i <= prm.max_iterations; ++i) {
        const T power = -st.g.dot(v);
        const bool uphill = !(power > T(0));
        if (!uphill) {
            ++n_positive;
            n_negative = 0;
            if (n_positive > prm.N_delay) {
                dt = min(dt * prm.f_inc, dt_max);
                alpha *= prm.f_alpha;
            }
        } else {
            n_positive = 0;
            ++n_negative;
            last_uphill = i;
            if (prm.N_P_negative_max > 0 && n_negative > prm.N_P_negative_max)
                return st.finish(status::stalled, i - 1,
                                 std::to_string(n_negative) +
                                     " consecutive steps with P = F.v <= 0 at iteration " +
                                     std::to_string(i) + ": max force " +
                                     detail::fmt(st.current.grad.max_abs) + ", dt " +
                                     detail::fmt(dt) + " (dt_min " + detail::fmt(dt_min) + ")");
            if (!(prm.initial_delay && i <= prm.N_delay)) {
                dt = max(dt * prm.f_dec, dt_min);
                alpha = prm.alpha0;
            }
        }
        // Kick v += dt F, mixing and drift (with the half step back when uphill) in one pass.
        vv = detail::kick_mix_drift(v, st.x, st.g, st.xt, dt, alpha, power, vv,
                                    st.current.grad.norm, uphill);

        if (auto done = detail::end_step(st, i, prm))
            return std::move(*done);
    }
    return st.finish(status::max_iterations, prm.max_iterations,
                     detail::fire_cap_diagnosis(st.current.grad.max_abs, prm.max_iterations, dt,
                                                alpha, last_uphill));
}

/// The original FIRE, Bitzek et al. (2006), with the semi-implicit Euler MD step and unit masses.
/// Each step (F = -g at the current x, as left by the previous MD step):
///
///     P = F.v                                                       (F1)
///     v = (1 - alpha) v + alpha |v| F/|F|                           (F2, before the P test)
///     if P > 0:  n += 1;  if n > N_min:  dt = min(dt f_inc, dt_max),  alpha = alpha f_alpha  (F3)
///     else:      dt = dt f_dec,  v = 0,  alpha = alpha_start,  n = 0                         (F4)
///     v = v + dt F,  x = x + dt v,  evaluate U(x), g(x)                                      (MD)
///
/// No half step back, no dt_min and no initial delay: the first step (v = 0, P = 0) already
/// halves dt. The mixing has no floor (see FIRE 2.0). Stops with status::stalled only if dt
/// underflows to 0 (or after max_stagnation steps without progress, if enabled).
template <objective P>
result<typename P::scalar> fire_original(P& p, dof_vector<typename P::scalar>& x,
                                         const fire_params<typename P::scalar>& prm = {}) {
    using T = typename P::scalar;
    using std::min;
    detail::validate(prm);
    detail::check_size(p, x, "fire");

    detail::evaluated_state<P> st(p, x);
    dof_vector<T> v = dof_vector<T>::Zero(x.size());
    if (auto done = st.start(prm.force_tol))
        return std::move(*done);

    const T dt_max = prm.dt_max_ratio * prm.dt0;
    T dt = prm.dt0, alpha = prm.alpha_start;
    long n_positive = 0, last_uphill = 0;
    for (long i = 1; i <= prm.max_iterations; ++i) {
        const T power = -st.g.dot(v);
        detail::mix(v, st.g, st.current.grad.norm, alpha);
        if (power > T(0)) {
            if (++n_positive > prm.N_min) {
                dt = min(dt * prm.f_inc, dt_max);
                alpha *= prm.f_alpha;
            }
        } else {
            dt *= prm.f_dec;
            v.setZero();
            alpha = prm.alpha_start;
            n_positive = 0;
            last_uphill = i;
            if (dt == T(0))
                return st.finish(status::stalled, i - 1,
                                 "time step underflowed to 0 at iteration " + std::to_string(i) +
                                     ": max force " + detail::fmt(st.current.grad.max_abs));
        }
        v.noalias() -= dt * st.g;
        st.xt.noalias() = st.x + dt * v;

        if (auto done = detail::end_step(st, i, prm))
            return std::move(*done);
    }
    return st.finish(status::max_iterations, prm.max_iterations,
                     detail::fire_cap_diagnosis(st.current.grad.max_abs, prm.max_iterations, dt,
                                                alpha, last_uphill));
}

/// FIRE 2.0 as a minimizer policy.
struct fire2_policy {
    template <class T>
    using params = fire2_params<T>;
    static constexpr std::string_view name = "fire2";

    template <objective P>
    static result<typename P::scalar> minimize(P& p, dof_vector<typename P::scalar>& x,
                                               const params<typename P::scalar>& prm = {}) {
        return fire2(p, x, prm);
    }
};

/// The original FIRE as a minimizer policy.
struct fire_original_policy {
    template <class T>
    using params = fire_params<T>;
    static constexpr std::string_view name = "fire";

    template <objective P>
    static result<typename P::scalar> minimize(P& p, dof_vector<typename P::scalar>& x,
                                               const params<typename P::scalar>& prm = {}) {
        return fire_original(p, x, prm);
    }
};

} // namespace granvox::minimize
