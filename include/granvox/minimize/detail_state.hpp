/// @file detail_state.hpp  The evaluated state the step-based minimizers share: x, U(x), g(x), a
/// trial point and its gradient, adopted by swapping buffers so the loop never copies or allocates.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "granvox/core/interrupt.hpp"
#include "granvox/minimize/objective.hpp"

namespace granvox::minimize::detail {

/// Energy, gradient summary and finiteness of one evaluation.
template <class T>
struct evaluation {
    T energy = 0;
    gradient_summary<T> grad;
    bool finite = true;
};

/// The stall test every minimiser shares: counts the iterations since the last progress, a new
/// lowest max |g_i| or an energy below the lowest one by more than noise |U|, and keeps the
/// longest such run (reported in result::longest_stagnation, so that a window can be chosen
/// from measurements).
template <class T>
class stagnation {
  public:
    void reset(T energy, T max_force) {
        energy_ = energy;
        force_ = max_force;
        count_ = 0;
    }

    /// Records one iteration; returns the number of iterations in a row without progress.
    long stagnant(T energy, T max_force, T noise) {
        using std::abs;
        bool progress = false;
        if (max_force < force_) {
            force_ = max_force;
            progress = true;
        }
        if (energy < energy_ - noise * abs(energy_)) {
            energy_ = energy;
            progress = true;
        }
        count_ = progress ? 0 : count_ + 1;
        longest_ = count_ > longest_ ? count_ : longest_;
        return count_;
    }

    long longest() const { return longest_; }

    std::string diagnosis(long iteration) const {
        return "stalled: no progress in " + std::to_string(count_) +
               " iterations (no new lowest max force, no energy decrease beyond round-off) at "
               "iteration " +
               std::to_string(iteration) + ": lowest max force " + fmt(force_) +
               ", lowest energy " + fmt(energy_) + " (round-off limit of the objective?)";
    }

  private:
    T energy_ = 0, force_ = 0;
    long count_ = 0, longest_ = 0;
};

/// x is the caller's vector and always holds the last finite state; g = dU/dx there. A trial
/// point xt (with gradient gt) is evaluated, then adopted with adopt(), which swaps the buffers.
/// The destructor gives the caller back its own buffer (one copy, at the end), so that x keeps
/// its storage whatever happens, also if the objective throws.
template <objective P>
class evaluated_state {
  public:
    using T = typename P::scalar;

    evaluated_state(P& p, dof_vector<T>& x_ref)
        : x(x_ref), g(x_ref.size()), xt(x_ref.size()), gt(x_ref.size()), p_(p),
          own_data_(x_ref.data()) {}

    evaluated_state(const evaluated_state&) = delete;
    evaluated_state& operator=(const evaluated_state&) = delete;

    ~evaluated_state() {
        if (x.data() != own_data_) { // x holds our buffer and xt the caller's: copy, swap back
            xt = x;
            x.swap(xt);
        }
    }

    /// Evaluates U and g at x (the starting point).
    evaluation<T> evaluate_current() {
        current = evaluate(x, g);
        return current;
    }

    /// The common start of every minimiser: evaluates the starting point and returns the result
    /// if there is nothing to do (non-finite start, or already max |g_i| <= force_tol).
    std::optional<result<T>> start(T force_tol) {
        const auto e0 = evaluate_current();
        stag_.reset(e0.energy, e0.grad.max_abs);
        if (!e0.finite)
            return finish(status::non_finite, 0, non_finite_diagnosis(0, e0.energy, e0.grad.bad));
        if (e0.grad.max_abs <= force_tol)
            return finish(status::converged, 0);
        return std::nullopt;
    }

    /// Evaluates U and gt at xt; adopt() makes it the current state.
    evaluation<T> evaluate_trial() {
        trial = evaluate(xt, gt);
        return trial;
    }

    /// The last evaluated trial (finite) becomes the current state: swaps x <-> xt, g <-> gt.
    void adopt() {
        x.swap(xt);
        g.swap(gt);
        std::swap(current, trial);
    }

    long evaluations() const { return evaluations_; }

    /// The stall test after an iteration (adopted or not): true when more than window
    /// iterations in a row made no progress (window 0: never).
    bool stalled(long window, T noise) {
        return stag_.stagnant(current.energy, current.grad.max_abs, noise) > window && window > 0;
    }

    /// The result for a stall detected at the given iteration.
    result<T> finish_stalled(long iteration) const {
        return finish(status::stalled, iteration, stag_.diagnosis(iteration));
    }

    /// A result at the current state.
    result<T> finish(status s, long iterations, std::string diagnosis = {}) const {
        result<T> r;
        r.stat = s;
        r.iterations = iterations;
        r.evaluations = evaluations_;
        r.energy = current.energy;
        r.max_force = current.grad.max_abs;
        r.longest_stagnation = stag_.longest();
        r.diagnosis = std::move(diagnosis);
        return r;
    }

    /// The result for a non-finite trial evaluation at the given iteration: x stays at the last
    /// finite state.
    result<T> finish_non_finite(long iteration) const {
        return finish(status::non_finite, iteration,
                      non_finite_diagnosis(iteration, trial.energy, trial.grad.bad));
    }

    dof_vector<T>& x;      ///< current (last finite) state: the caller's vector
    dof_vector<T> g;       ///< gradient at x
    dof_vector<T> xt, gt;  ///< trial point and its gradient
    evaluation<T> current; ///< U and |g| at x
    evaluation<T> trial;   ///< U and |gt| at xt

  private:
    evaluation<T> evaluate(const dof_vector<T>& at, dof_vector<T>& grad) {
        using std::isfinite;
        check_interrupt(); // core/interrupt.hpp: a hook may cancel here, x untouched
        ++evaluations_;
        evaluation<T> e;
        e.energy = static_cast<T>(p_.energy_gradient(at, grad));
        e.grad = summarize(grad);
        e.finite = isfinite(e.energy) && e.grad.bad < 0;
        return e;
    }

    P& p_;
    stagnation<T> stag_;
    const T* own_data_;
    long evaluations_ = 0;
};

} // namespace granvox::minimize::detail
