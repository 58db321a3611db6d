/// @file objective.hpp  What a minimizer sees: the objective concept over a flat vector of degrees
/// of freedom, the result of a minimization and the minimizer (policy) concept.
///
/// Every minimizer stops on the maximum force component, max_i |g_i| <= force_tol with
/// g = dU/dx (paper criterion, default 1e-14). The tolerance is absolute in the units of the
/// objective and nothing else in the minimizers is: there are no absolute floors or epsilons that
/// would make 1e-14 unreachable in double precision.
#pragma once

#include <cmath>
#include <concepts>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "granvox/core/dimension.hpp"

namespace granvox::minimize {

/// A flat vector of degrees of freedom (grain coordinates, free boundary vertices, ...).
template <class T>
using dof_vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;

/// An energy U(x) with its gradient, over dof() degrees of freedom.
template <class P>
concept objective =
    // The scalar type fixes the precision of the whole minimization (double, long double).
    requires {
    typename P::scalar;
}
&&real_scalar<typename P::scalar>&& requires(P& p, const dof_vector<typename P::scalar>& x,
                                             dof_vector<typename P::scalar>& g) {
    // The minimizer sizes its work vectors once, before the loop, from dof().
    { p.dof() } -> std::convertible_to<Eigen::Index>;
    // One call gives U(x) and writes g = dU/dx into the pre-sized g: energy and forces of a
    // packing share the contact search, so they are never requested separately. p is not
    // const: an objective may update caches (neighbour lists) as x moves.
    { p.energy_gradient(x, g) } -> std::convertible_to<typename P::scalar>;
};

/// Why a minimizer stopped.
enum class status {
    converged,      ///< max_i |g_i| <= force_tol
    max_iterations, ///< the iteration cap was reached first
    non_finite,     ///< the objective returned a NaN or infinite energy or gradient component
    stalled,        ///< no further progress possible: the stall test (no new lowest max |g_i|
                    ///< and no energy decrease beyond round-off in max_stagnation iterations,
                    ///< every minimiser), or FIRE: too many uphill steps in a row; L-BFGS: line
                    ///< search failed, also after a steepest-descent retry; Newton: no step
                    ///< lowers U or max |g_i|
};

/// Name of a status, as printed in logs.
inline std::string_view to_string(status s) {
    switch (s) {
    case status::converged:
        return "converged";
    case status::max_iterations:
        return "max_iterations";
    case status::non_finite:
        return "non_finite";
    case status::stalled:
        return "stalled";
    }
    return "unknown";
}

/// Outcome of a minimization; x itself is updated in place.
template <class T>
struct result {
    status stat = status::max_iterations;
    /// Steps taken (FIRE: MD steps; L-BFGS: accepted line searches); for non_finite, the step
    /// whose evaluation failed (not applied to x).
    long iterations = 0;
    long evaluations = 0; ///< calls of energy_gradient, the initial one included
    T energy = 0;         ///< U at the returned x
    T max_force = 0;      ///< max_i |g_i| at the returned x
    /// The longest run of iterations without progress (no new lowest max |g_i|, no energy
    /// decrease beyond round-off): what the stall test (max_stagnation) compares with its window.
    long longest_stagnation = 0;
    std::string diagnosis; ///< a human sentence when not converged, empty otherwise

    /// stat == status::converged.
    bool converged() const { return stat == status::converged; }
};

/// A minimizer policy M, so that an algorithm can be templated on its minimizer: M::params<T> is
/// its parameter struct and M::minimize(p, x, params) runs it on objective P from x.
template <class M, class P>
concept minimizer = objective<P> && requires {
    typename M::template params<typename P::scalar>;
} && requires(P& p, dof_vector<typename P::scalar>& x,
              const typename M::template params<typename P::scalar>& prm) {
    { M::name } -> std::convertible_to<std::string_view>;
    { M::minimize(p, x, prm) } -> std::same_as<result<typename P::scalar>>;
};

namespace detail {

/// What one evaluation of the objective left in g: max |g_i|, |g| and the first non-finite
/// component (-1 if none).
template <class T>
struct gradient_summary {
    T max_abs = 0;
    T norm = 0;
    Eigen::Index bad = -1;
};

/// One pass for the common case (|g|^2 finite implies every component finite), a second one
/// only when something is wrong or |g|^2 overflowed.
template <class T>
gradient_summary<T> summarize(const dof_vector<T>& g) {
    using std::sqrt, std::isfinite;
    gradient_summary<T> s;
    if (g.size() == 0)
        return s;
    const T n2 = g.squaredNorm();
    if (!isfinite(n2)) {
        for (Eigen::Index i = 0; i < g.size(); ++i)
            if (!isfinite(g[i])) {
                s.bad = i;
                return s;
            }
        s.norm = g.stableNorm(); // finite components whose squares overflowed
    } else {
        s.norm = sqrt(n2);
    }
    s.max_abs = g.template lpNorm<Eigen::Infinity>();
    return s;
}

/// A number in diagnoses: 3 significant digits.
template <class T>
std::string fmt(T v) {
    std::ostringstream os;
    os.precision(3);
    os << v;
    return os.str();
}

/// "non-finite energy at iteration 17" or "non-finite gradient at iteration 17 (component 5)".
template <class T>
std::string non_finite_diagnosis(long iteration, T energy, Eigen::Index component) {
    using std::isfinite;
    std::string s = "non-finite ";
    if (component >= 0)
        s += "gradient at iteration " + std::to_string(iteration) + " (component " +
             std::to_string(component) + ")";
    else
        s += "energy " + fmt(energy) + " at iteration " + std::to_string(iteration);
    if (component >= 0 && !isfinite(energy))
        s += " and non-finite energy";
    return s + (iteration > 0 ? "; x is the last finite state" : " (the starting point)");
}

/// x.size() must equal p.dof().
template <objective P>
void check_size(P& p, const dof_vector<typename P::scalar>& x, std::string_view who) {
    const Eigen::Index n = static_cast<Eigen::Index>(p.dof());
    if (x.size() != n)
        throw std::invalid_argument(std::string(who) + ": x has " + std::to_string(x.size()) +
                                    " components but the objective has " + std::to_string(n) +
                                    " degrees of freedom");
}

/// Throws std::invalid_argument(who: what) unless ok (written so that NaN parameters fail).
inline void require(bool ok, std::string_view who, std::string_view what) {
    if (!ok)
        throw std::invalid_argument(std::string(who) + ": " + std::string(what));
}

} // namespace detail

} // namespace granvox::minimize
