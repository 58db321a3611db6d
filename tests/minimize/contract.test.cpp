/// @file contract.test.cpp  The minimisers' contract, written once and run over every policy of
/// minimize::policies (in double and long double, each minimiser with its own budgets), the
/// run-time choice of a minimiser, then what is specific to FIRE, to L-BFGS and to damped Newton.
///
/// Sections:
///   1. concepts and names
///   2. the contract: convergence within budget (ill-conditioned quadratic, Rosenbrock, contact
///      ring), no absolute floor, non-finite stop, iteration cap, parameter validation, what x and
///      the result guarantee
///   3. minimize::choice, minimize::run and minimize::method_names
///   4. FIRE 2.0 and the original FIRE only
///   5. L-BFGS only
///   6. damped Newton only (and the test problems' Hessians)
#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "granvox/minimize/choice.hpp"
#include "granvox/minimize/fire.hpp"
#include "granvox/minimize/lbfgs.hpp"
#include "granvox/minimize/newton.hpp"
#include "support/configs.hpp"
#include "support/minimize_problems.hpp"

using namespace granvox::minimize;
using granvox::test::close;

namespace {

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Random start in [-1, 1)^n.
template <class T>
dof_vector<T> random_start(Eigen::Index n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    dof_vector<T> x(n);
    for (auto& xi : x)
        xi = T(2) * T(problems::uniform01(rng)) - T(1);
    return x;
}

/// max_i |dU/dx_i| of p at x.
template <class T>
T max_abs_gradient(auto& p, const dof_vector<T>& x) {
    dof_vector<T> g(x.size());
    p.energy_gradient(x, g);
    return g.template lpNorm<Eigen::Infinity>();
}

/// Same size and every component equal (NaN never is).
template <class T>
bool bitwise_equal(const dof_vector<T>& a, const dof_vector<T>& b) {
    return a.size() == b.size() && (a.array() == b.array()).all();
}

std::string upper(std::string_view s) {
    std::string u(s);
    for (char& ch : u)
        ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    return u;
}

/// U = 1/2 sum_k k_k x_k^2, recording every evaluated x (evaluation j + 1 is the state after
/// step j).
template <class T>
struct recorded_quadratic {
    using scalar = T;
    dof_vector<T> k;
    std::vector<dof_vector<T>> xs;
    Eigen::Index dof() const { return k.size(); }
    T energy_gradient(const dof_vector<T>& x, dof_vector<T>& g) {
        xs.push_back(x);
        g = k.cwiseProduct(x);
        return x.dot(g) / T(2);
    }
};

/// U = sum_i sqrt(1 + x_i^2) - 1: forces bounded by 1, so a time step that is too large for the
/// curvature at 0 makes the dynamics overshoot at every step without ever blowing up.
template <class T>
struct bounded_force_well {
    using scalar = T;
    Eigen::Index n;
    Eigen::Index dof() const { return n; }
    T energy_gradient(const dof_vector<T>& x, dof_vector<T>& g) {
        using std::sqrt;
        T u = 0;
        for (Eigen::Index i = 0; i < n; ++i) {
            const T s = sqrt(T(1) + x[i] * x[i]);
            u += s - T(1);
            g[i] = x[i] / s;
        }
        return u;
    }
};

/// The true energy with a wrong gradient after `honest` evaluations: -dU/dx (pointing uphill),
/// so no step along the claimed descent direction decreases U.
template <objective P>
struct lying_gradient {
    using scalar = typename P::scalar;
    P& inner;
    long honest;
    long calls = 0;
    Eigen::Index dof() const { return static_cast<Eigen::Index>(inner.dof()); }
    scalar energy_gradient(const dof_vector<scalar>& x, dof_vector<scalar>& g) {
        const scalar u = inner.energy_gradient(x, g);
        if (++calls > honest)
            g = -g;
        return u;
    }
    /// The true Hessian.
    Eigen::SparseMatrix<scalar> hessian(const dof_vector<scalar>& x) const {
        return inner.hessian(x);
    }
};

/// Throws on evaluation `throw_at`.
struct throwing {
    using scalar = double;
    problems::quadratic<double>& inner;
    long throw_at;
    long calls = 0;
    Eigen::Index dof() const { return inner.dof(); }
    double energy_gradient(const dof_vector<double>& x, dof_vector<double>& g) {
        if (++calls == throw_at)
            throw std::runtime_error("objective failed");
        return inner.energy_gradient(x, g);
    }
    Eigen::SparseMatrix<double> hessian(const dof_vector<double>& x) const {
        return inner.hessian(x);
    }
};

// ---------------------------------------------------------------------------------------------
// The budget table: what the contract allows each minimiser
// ---------------------------------------------------------------------------------------------

/// Most iterations and evaluations (the initial one included) a run may take.
struct budget {
    long iterations;
    long evaluations;
};

/// add(what, set) appends the default parameters P changed by set(P&), labelled what, to out.
template <class P>
auto invalid_adder(std::vector<std::pair<const char*, P>>& out) {
    return [&out](const char* what, auto set) {
        P prm;
        set(prm);
        out.emplace_back(what, prm);
    };
}

/// Per minimiser policy M: its method, what its results look like, the tolerances it is held to
/// where round-off differs between minimisers, its invalid parameters and its budgets per
/// problem. The budgets are those the former fire.test.cpp and lbfgs.test.cpp asserted (with the
/// counts they recorded as measured, in double); the runs use the same parameters as those tests.
template <class M>
struct contract_traits;

/// What the first-order minimisers (FIRE 2.0, FIRE, L-BFGS) share.
struct first_order_traits {
    /// An iteration cap far from enough on the 50-dimensional quadratic, and evaluations that
    /// stay finite before the poisoned one: neither is met before convergence.
    static constexpr long cap = 100;
    static constexpr long finite_evaluations = 8;
    /// They reach the global minimum of Rosenbrock from the standard start, and move along the
    /// ring's translation only by the forces, which have none along it.
    static constexpr bool rosenbrock_10_global = true;
    template <class T>
    static T centre_drift() {
        return T(1e-12);
    }
};

/// What the two FIRE variants share.
struct fire_traits : first_order_traits {
    /// One evaluation per MD step: evaluations == iterations + 1, and a non-finite evaluation is
    /// the step that produced it.
    static constexpr bool one_evaluation_per_step = true;
    /// choice::dt0 is their initial time step.
    static constexpr bool uses_dt0 = true;
    /// The diagnosis at the cap: "max force F after N iterations (dt D, alpha A, last uphill step
    /// at iteration K)" (or ", no uphill step)"); the first entry follows "after N iterations ".
    static constexpr std::string_view cap_diagnosis[] = {"(dt ", ", alpha ", "uphill step"};

    /// In double one ulp of x_i near 1 moves dU/dx_i of Rosenbrock by 4.4e-14, so 1e-14 is met
    /// only on exact lattice points; FIRE cannot aim at them and oscillates at ~4e-14: double asks
    /// for 1e-13 (2 and 10 dimensions). In long double 1e-14 is met.
    template <class T>
    static T rosenbrock_tol(Eigen::Index) {
        return std::numeric_limits<T>::digits > std::numeric_limits<double>::digits ? T(1e-14)
                                                                                    : T(1e-13);
    }

    /// Scaling x (and x*) of the quadratic by s changes no FIRE parameter: dt is a time and the
    /// curvature is unchanged.
    template <class Params, class T>
    static void scale_lengths(Params&, T) {}

    // The budgets of both variants, from the former fire.test.cpp: the quadratic < 3000
    // iterations (measured 2065 FIRE 2.0, 1840 FIRE); Rosenbrock < 3000 in 2 and 10 dimensions
    // (measured 920-1970 over both variants, per run not recorded); the ring < 500 (measured 316
    // FIRE 2.0, 367 FIRE).
    static constexpr budget quadratic{3000, 3001};
    static constexpr budget rosenbrock_2{3000, 3001};
    static constexpr budget rosenbrock_10{3000, 3001};
    static constexpr budget ring{500, 501};
};

template <>
struct contract_traits<fire2_policy> : fire_traits {
    static constexpr method which = method::fire2;

    template <class T>
    static std::vector<std::pair<const char*, fire2_params<T>>> invalid_params() {
        using P = fire2_params<T>;
        std::vector<std::pair<const char*, P>> out;
        auto add = invalid_adder(out);
        add("dt0 = 0", [](P& prm) { prm.dt0 = 0; });
        add("dt0 = inf", [](P& prm) { prm.dt0 = std::numeric_limits<T>::infinity(); });
        add("dt_min_ratio = 0", [](P& prm) { prm.dt_min_ratio = 0; });
        add("f_dec = 2", [](P& prm) { prm.f_dec = 2; });
        add("alpha0 = NaN", [](P& prm) { prm.alpha0 = std::numeric_limits<T>::quiet_NaN(); });
        add("N_delay = -1", [](P& prm) { prm.N_delay = -1; });
        return out;
    }
};

template <>
struct contract_traits<fire_original_policy> : fire_traits {
    static constexpr method which = method::fire;

    template <class T>
    static std::vector<std::pair<const char*, fire_params<T>>> invalid_params() {
        using P = fire_params<T>;
        std::vector<std::pair<const char*, P>> out;
        auto add = invalid_adder(out);
        add("dt0 = 0", [](P& prm) { prm.dt0 = 0; });
        add("dt_max_ratio = 0.5", [](P& prm) { prm.dt_max_ratio = T(1) / 2; });
        add("f_dec = 1 (the original FIRE needs f_dec < 1)", [](P& prm) { prm.f_dec = 1; });
        add("alpha_start = NaN",
            [](P& prm) { prm.alpha_start = std::numeric_limits<T>::quiet_NaN(); });
        add("N_min = -1", [](P& prm) { prm.N_min = -1; });
        return out;
    }
};

template <>
struct contract_traits<lbfgs_policy> : first_order_traits {
    static constexpr method which = method::lbfgs;
    /// Line searches: one evaluation or more per iteration.
    static constexpr bool one_evaluation_per_step = false;
    /// choice::dt0 is a FIRE setting: L-BFGS ignores it.
    static constexpr bool uses_dt0 = false;
    /// "max force F after N iterations (energy U, K pairs in the history)".
    static constexpr std::string_view cap_diagnosis[] = {"(energy ", " pairs in the history)"};

    /// L-BFGS aims at the Rosenbrock minimum and lands on the double lattice in 2 dimensions, not
    /// in 10 (see fire_traits::rosenbrock_tol): 1e-13 there, 1e-14 otherwise.
    template <class T>
    static T rosenbrock_tol(Eigen::Index n) {
        return n == 10 && std::numeric_limits<T>::digits == std::numeric_limits<double>::digits
                   ? T(1e-13)
                   : T(1e-14);
    }

    /// first_step is a length (the largest coordinate move of a steepest-descent step): it
    /// scales with x.
    template <class T>
    static void scale_lengths(lbfgs_params<T>& prm, T s) {
        prm.first_step *= s;
    }

    // Former lbfgs.test.cpp: iterations < 1500, measured 1168 iterations and 1235 evaluations
    // (double); evaluations were only bounded by 2 x iterations: here 1.6 x the measured 1235.
    static constexpr budget quadratic{1500, 2000};
    // Former lbfgs.test.cpp: iterations < 150 in 2 and 10 dimensions, measured 41 (2D) and
    // 95-99 (10D): 2D tightened to 90 (2.2 x 41). Evaluations were neither asserted nor
    // measured: generous but finite, 2 x the iteration budget.
    static constexpr budget rosenbrock_2{90, 180};
    static constexpr budget rosenbrock_10{150, 300};
    // Former lbfgs.test.cpp: iterations < 150, measured 74 iterations, 83 evaluations.
    static constexpr budget ring{150, 170};

    template <class T>
    static std::vector<std::pair<const char*, lbfgs_params<T>>> invalid_params() {
        using P = lbfgs_params<T>;
        std::vector<std::pair<const char*, P>> out;
        auto add = invalid_adder(out);
        add("history = 0", [](P& prm) { prm.history = 0; });
        add("c1 = 0.95 >= c2", [](P& prm) { prm.c1 = T(95) / 100; });
        add("energy_noise = -1", [](P& prm) { prm.energy_noise = -1; });
        add("max_line_search = 0", [](P& prm) { prm.max_line_search = 0; });
        add("first_step = 0", [](P& prm) { prm.first_step = 0; });
        return out;
    }
};

template <>
struct contract_traits<newton_policy> {
    static constexpr method which = method::newton;
    /// One evaluation per trial step, a rejected trial included.
    static constexpr bool one_evaluation_per_step = false;
    static constexpr bool uses_dt0 = false;
    /// "max force F after N iterations (energy U, damping M)".
    static constexpr std::string_view cap_diagnosis[] = {"(energy ", ", damping "};
    /// Newton walks to the quadratic's minimum in steps of max_step (0.2) and then lands on it:
    /// from a start in [-1, 1)^50 that is at most 11 steps, so the cap is 4, and the energy is
    /// poisoned from the second evaluation on.
    static constexpr long cap = 4;
    static constexpr long finite_evaluations = 1;

    /// Newton aims at the lattice point like L-BFGS; 1e-13 in 10 dimensions in double.
    template <class T>
    static T rosenbrock_tol(Eigen::Index n) {
        return contract_traits<lbfgs_policy>::rosenbrock_tol<T>(n);
    }

    /// max_step is a length.
    template <class T>
    static void scale_lengths(newton_params<T>& prm, T s) {
        prm.max_step *= s;
    }

    /// From the standard start of the 10-dimensional Rosenbrock function Newton descends into
    /// the local minimum near x_0 = -1 (problems::rosenbrock), the first-order minimisers into
    /// the global one.
    static constexpr bool rosenbrock_10_global = false;
    /// The ring's translation is an exact zero mode of H: the damping mu = 1e-10 max H_ii turns
    /// the round-off of sum_i g_i into a translation of ~eps |g| / mu (measured 2.2e-7 in double,
    /// 2.9e-10 in long double).
    template <class T>
    static T centre_drift() {
        return T(1e-6);
    }

    // Measured (double; long double the same counts): the quadratic 10 iterations, 11
    // evaluations (capped steps, then the landing), Rosenbrock 2: 24, 10: 31, the ring 4.
    static constexpr budget quadratic{15, 20};
    static constexpr budget rosenbrock_2{40, 80};
    static constexpr budget rosenbrock_10{50, 100};
    static constexpr budget ring{10, 20};

    template <class T>
    static std::vector<std::pair<const char*, newton_params<T>>> invalid_params() {
        using P = newton_params<T>;
        std::vector<std::pair<const char*, P>> out;
        auto add = invalid_adder(out);
        add("max_step = 0", [](P& prm) { prm.max_step = 0; });
        add("max_step = inf", [](P& prm) { prm.max_step = std::numeric_limits<T>::infinity(); });
        add("min_damping = 0", [](P& prm) { prm.min_damping = 0; });
        add("min_damping = 1", [](P& prm) { prm.min_damping = 1; });
        add("energy_noise = NaN",
            [](P& prm) { prm.energy_noise = std::numeric_limits<T>::quiet_NaN(); });
        add("max_retries = 0", [](P& prm) { prm.max_retries = 0; });
        add("polish_iterations = -1", [](P& prm) { prm.polish_iterations = -1; });
        return out;
    }
};

/// One instantiation of the contract: minimiser policy M at scalar type T.
template <class M, class T>
struct case_ {
    using policy = M;
    using scalar = T;
    using traits = contract_traits<M>;
    static std::string label() {
        return std::string(M::name) + (std::is_same_v<T, double> ? " (double)" : " (long double)");
    }
};

/// The parameters of M for a contract run: the settings every minimiser shares through
/// minimize::choice (as the CLI and jam() pass them), the rest at M's defaults. dt0 = 0.1 suits
/// the problems whose stiffest mode has curvature 1 (FIRE is stable up to dt_max = 10 dt0 = 1);
/// L-BFGS ignores it.
template <class M, class T>
typename M::template params<T> settings(T force_tol, long max_iterations = 10'000'000,
                                        T dt0 = T(1) / 10) {
    choice<T> c;
    c.which = contract_traits<M>::which;
    c.force_tol = force_tol;
    c.max_iterations = max_iterations;
    c.dt0 = dt0;
    return c.template params<M>();
}

/// r stayed within budget b; the evaluations are consistent with the iterations.
template <class Traits, class T>
void check_budget(const result<T>& r, const budget& b) {
    CHECK(r.iterations <= b.iterations);
    CHECK(r.evaluations <= b.evaluations);
    CHECK(r.evaluations >= r.iterations + 1);
    if constexpr (Traits::one_evaluation_per_step)
        CHECK(r.evaluations == r.iterations + 1);
}

template <class T>
void check_same_result(const result<T>& a, const result<T>& b) {
    CHECK(a.stat == b.stat);
    CHECK(a.iterations == b.iterations);
    CHECK(a.evaluations == b.evaluations);
    CHECK(a.energy == b.energy);
    CHECK(a.max_force == b.max_force);
    CHECK(a.diagnosis == b.diagnosis);
}

// ---------------------------------------------------------------------------------------------
// 1. Concepts and names
// ---------------------------------------------------------------------------------------------

struct no_scalar {
    Eigen::Index dof() const { return 1; }
    double energy_gradient(const dof_vector<double>&, dof_vector<double>&) { return 0; }
};
struct integer_scalar {
    using scalar = int;
    Eigen::Index dof() const { return 1; }
    int energy_gradient(const dof_vector<int>&, dof_vector<int>&) { return 0; }
};
struct no_gradient {
    using scalar = double;
    Eigen::Index dof() const { return 1; }
    double energy(const dof_vector<double>&) { return 0; }
};
struct no_dof {
    using scalar = double;
    double energy_gradient(const dof_vector<double>&, dof_vector<double>&) { return 0; }
};
/// Eigen::Ref parameters are fine: a dof_vector binds to them.
struct by_ref {
    using scalar = long double;
    int dof() const { return 2; }
    long double energy_gradient(const Eigen::Ref<const dof_vector<long double>>& x,
                                Eigen::Ref<dof_vector<long double>> g) {
        g = x;
        return x.squaredNorm() / 2;
    }
};

static_assert(objective<problems::quadratic<double>>);
static_assert(objective<problems::rosenbrock<long double>>);
static_assert(objective<problems::contact_ring<double>>);
static_assert(objective<problems::poisoned<problems::quadratic<double>>>);
static_assert(objective<by_ref>);
static_assert(!objective<no_scalar>);
static_assert(!objective<integer_scalar>);
static_assert(!objective<no_gradient>);
static_assert(!objective<no_dof>);
static_assert(!objective<int>);

static_assert(minimizer<fire2_policy, problems::quadratic<double>>);
static_assert(minimizer<fire_original_policy, problems::quadratic<long double>>);
static_assert(minimizer<lbfgs_policy, by_ref>);
static_assert(minimizer<newton_policy, problems::quadratic<double>>);
static_assert(hessian_objective<problems::poisoned<problems::contact_ring<long double>>>);
static_assert(!minimizer<newton_policy, by_ref>); // no Hessian
static_assert(!minimizer<int, problems::quadratic<double>>);
static_assert(!minimizer<fire2_policy, no_scalar>);

/// What a scene templated on its minimizer looks like.
template <class M, objective P>
requires minimizer<M, P> result<typename P::scalar> relax(P& p, dof_vector<typename P::scalar>& x) {
    typename M::template params<typename P::scalar> prm;
    return M::minimize(p, x, prm);
}

} // namespace

// Every minimiser, at every scalar type the contract runs in.
#define GRANVOX_MINIMIZER_CASES                                                                    \
    case_<fire2_policy, double>, case_<fire_original_policy, double>, case_<lbfgs_policy, double>, \
        case_<newton_policy, double>, case_<fire2_policy, long double>,                            \
        case_<fire_original_policy, long double>, case_<lbfgs_policy, long double>,                \
        case_<newton_policy, long double>
// Every minimiser, once (properties that do not depend on the scalar type).
#define GRANVOX_MINIMIZERS fire2_policy, fire_original_policy, lbfgs_policy, newton_policy

TEST_CASE("status names") {
    CHECK(to_string(status::converged) == "converged");
    CHECK(to_string(status::max_iterations) == "max_iterations");
    CHECK(to_string(status::non_finite) == "non_finite");
    CHECK(to_string(status::stalled) == "stalled");
    result<double> r;
    CHECK(!r.converged());
    r.stat = status::converged;
    CHECK(r.converged());
}

// ---------------------------------------------------------------------------------------------
// 2. The contract
// ---------------------------------------------------------------------------------------------

TEST_CASE_TEMPLATE("contract: convergence on a 50-dimensional quadratic of condition 1e4", C,
                   GRANVOX_MINIMIZER_CASES) {
    using M = typename C::policy;
    using T = typename C::scalar;
    const std::string label = C::label();
    CAPTURE(label);
    // lambda in [1e-4, 1]: FIRE is stable with dt_max = 10 dt0 = 1.
    problems::quadratic<T> q(50, T(1e4), 7);
    dof_vector<T> x = random_start<T>(50, 3);
    const auto r = M::minimize(q, x, settings<M, T>(T(1e-14)));
    CHECK(r.stat == status::converged);
    CHECK(r.diagnosis.empty());
    CHECK(r.max_force <= T(1e-14));
    check_budget<typename C::traits>(r, C::traits::quadratic);
    // The reported values are those of the returned x.
    dof_vector<T> g(50);
    CHECK(q.energy_gradient(x, g) == r.energy);
    CHECK(g.template lpNorm<Eigen::Infinity>() == r.max_force);
    // Position error: |x - x*| <= |g| / lambda_min (exact gradient A (x - x*)).
    const T err = (x - q.x_star).norm();
    CHECK(err <= T(1.001) * g.norm() / q.lambda_min());
    CHECK(err <= T(1e-9));
}

TEST_CASE_TEMPLATE("contract: convergence on the Rosenbrock function in 2 and 10 dimensions", C,
                   GRANVOX_MINIMIZER_CASES) {
    using M = typename C::policy;
    using T = typename C::scalar;
    const std::string label = C::label();
    CAPTURE(label);
    // lambda_max ~ 1000 at the minimum: dt0 = 0.002 keeps FIRE's dt_max = 0.02 below the
    // stability limit 2 / sqrt(1000) = 0.063.
    for (const Eigen::Index n : {2, 10}) {
        CAPTURE(n);
        const T tol = C::traits::template rosenbrock_tol<T>(n);
        problems::rosenbrock<T> rb(n);
        dof_vector<T> x = rb.start();
        const auto r = M::minimize(rb, x, settings<M, T>(tol, 10'000'000, T(0.002)));
        CHECK(r.stat == status::converged);
        CHECK(r.max_force <= tol);
        check_budget<typename C::traits>(r, n == 2 ? C::traits::rosenbrock_2
                                                   : C::traits::rosenbrock_10);
        if (n == 2 || C::traits::rosenbrock_10_global)
            CHECK((x.array() - T(1)).abs().maxCoeff() <= T(1e-12));
        else // the local minimum near x_0 = -1
            CHECK((x[0] > T(-1) && x[0] < T(-0.99)));
    }
}

TEST_CASE_TEMPLATE("contract: convergence on a ring of one-sided harmonic contacts", C,
                   GRANVOX_MINIMIZER_CASES) {
    using M = typename C::policy;
    using T = typename C::scalar;
    const std::string label = C::label();
    CAPTURE(label);
    // 24 unit grains on a ring of length 18, positions in [-9, 9): equal spacing 3/4 is the
    // minimum, U_min = 0.75 != 0 (the last steps are below the round-off of U). The start has
    // gaps up to 1.15, i.e. some contacts open.
    problems::contact_ring<T> ring(24, T(18));
    const dof_vector<T> x0 = ring.start(T(0.2), 11);
    bool some_open = false;
    for (Eigen::Index i = 0; i < 24; ++i)
        some_open = some_open || ring.gap(x0, i) > T(1);
    CHECK(some_open);
    dof_vector<T> x = x0;
    const auto r = M::minimize(ring, x, settings<M, T>(T(1e-14)));
    CHECK(r.stat == status::converged);
    CHECK(r.max_force <= T(1e-14));
    check_budget<typename C::traits>(r, C::traits::ring);
    T worst_gap = 0;
    for (Eigen::Index i = 0; i < 24; ++i)
        worst_gap = std::max(worst_gap, std::abs(ring.gap(x, i) - T(0.75)));
    CHECK(worst_gap <= T(1e-13));
    CHECK(close<T>(r.energy, ring.min_energy(), T(1e-14)));
    // The zero mode (a rigid translation) carries no force: the centre stays put (up to the
    // round-off that a damped Newton step amplifies, see the traits).
    CHECK(std::abs(x.sum() - x0.sum()) <= C::traits::template centre_drift<T>());
}

TEST_CASE_TEMPLATE("contract: no absolute floor: exact scale invariance", C,
                   GRANVOX_MINIMIZER_CASES) {
    using M = typename C::policy;
    using T = typename C::scalar;
    const std::string label = C::label();
    CAPTURE(label);
    // With x* = 0 the quadratic problem scaled by s = 2^-40 is exactly the scaled problem in
    // floating point (powers of two commute with rounding). Without an absolute threshold, the
    // scaled run (initial max force ~1e-12) takes exactly the same steps. Any floor such as
    // "mix only if |F| > 1e-10" would break this. Lengths among the parameters (L-BFGS's
    // first_step) are scaled too. Capped at the quadratic budget to 1e-14 (a generous cap for
    // 1e-3, which these tests never measured).
    problems::quadratic<T> q(50, T(1e4), 7);
    q.x_star.setZero();
    const dof_vector<T> x0 = random_start<T>(50, 5);
    const T s = std::ldexp(T(1), -40);
    const long cap = C::traits::quadratic.iterations;
    const auto pa = settings<M, T>(T(1e-3), cap);
    auto pb = settings<M, T>(s * T(1e-3), cap);
    C::traits::scale_lengths(pb, s);
    dof_vector<T> xa = x0, xb = s * x0;
    const auto ra = M::minimize(q, xa, pa);
    const auto rb = M::minimize(q, xb, pb);
    REQUIRE(ra.stat == status::converged);
    REQUIRE(rb.stat == status::converged);
    CHECK(ra.iterations > 0);
    CHECK(rb.iterations == ra.iterations);
    CHECK(rb.evaluations == ra.evaluations);
    CHECK(rb.max_force == s * ra.max_force);
    CHECK(rb.energy == s * s * ra.energy);
    CHECK(bitwise_equal<T>(xb, s * xa));
}

TEST_CASE_TEMPLATE("contract: a non-finite energy or gradient stops with status::non_finite", C,
                   GRANVOX_MINIMIZER_CASES) {
    using M = typename C::policy;
    using T = typename C::scalar;
    const std::string label = C::label();
    CAPTURE(label);
    problems::quadratic<T> q(10, T(100), 1);
    // Evaluations 1..finite are finite, the next is not (8 for the first-order minimisers).
    constexpr long finite = C::traits::finite_evaluations;
    for (const Eigen::Index component : {Eigen::Index(-1), Eigen::Index(3)}) {
        CAPTURE(component);
        problems::poisoned<problems::quadratic<T>> p{q, finite, component, 0, {}};
        dof_vector<T> x = random_start<T>(10, 2);
        const auto r = M::minimize(p, x, settings<M, T>(T(1e-14)));
        CHECK(r.stat == status::non_finite);
        CHECK(r.evaluations == finite + 1); // stops at the first non-finite evaluation
        CHECK(r.iterations >= 1);
        CHECK(r.iterations <= finite);
        if constexpr (C::traits::one_evaluation_per_step) {
            // Every evaluation is a step: the 9th is step 8, and x the state of evaluation 8.
            CHECK(r.iterations == finite);
            CHECK(bitwise_equal<T>(x, p.last_finite_x));
        }
        CAPTURE(r.diagnosis);
        const std::string at = "at iteration " + std::to_string(r.iterations);
        if (component >= 0)
            CHECK(r.diagnosis.find("non-finite gradient " + at + " (component 3)") == 0);
        else
            CHECK((r.diagnosis.find("non-finite energy ") == 0 &&
                   r.diagnosis.find(" " + at + ";") != std::string::npos));
        CHECK(r.diagnosis.find("x is the last finite state") != std::string::npos);
        // x is the last accepted (finite) state, reported with its energy and force.
        dof_vector<T> g(10);
        CHECK(q.energy_gradient(x, g) == r.energy);
        CHECK(g.template lpNorm<Eigen::Infinity>() == r.max_force);
    }
    // Non-finite at the start: nothing is done.
    problems::poisoned<problems::quadratic<T>> p{q, 0, -1, 0, {}};
    const dof_vector<T> x0 = random_start<T>(10, 2);
    dof_vector<T> x = x0;
    const auto r = M::minimize(p, x, settings<M, T>(T(1e-14)));
    CHECK(r.stat == status::non_finite);
    CHECK(r.iterations == 0);
    CHECK(r.evaluations == 1);
    CAPTURE(r.diagnosis);
    CHECK(r.diagnosis.find("at iteration 0 (the starting point)") != std::string::npos);
    CHECK(bitwise_equal<T>(x, x0));
}

TEST_CASE_TEMPLATE("contract: the iteration cap stops with status::max_iterations and a diagnosis",
                   C, GRANVOX_MINIMIZER_CASES) {
    using M = typename C::policy;
    using T = typename C::scalar;
    const std::string label = C::label();
    CAPTURE(label);
    // The cap is far from enough on this problem for every minimiser (see the budgets).
    problems::quadratic<T> q(50, T(1e4), 7);
    constexpr long cap = C::traits::cap;
    dof_vector<T> x = random_start<T>(50, 3);
    const auto r = M::minimize(q, x, settings<M, T>(T(1e-14), cap));
    CHECK(r.stat == status::max_iterations);
    CHECK(r.iterations == cap);
    CHECK(r.evaluations >= cap + 1);
    if constexpr (C::traits::one_evaluation_per_step)
        CHECK(r.evaluations == cap + 1);
    CHECK(r.max_force > T(1e-14));
    CAPTURE(r.diagnosis);
    CHECK(r.diagnosis.find("max force ") == 0);
    CHECK(r.diagnosis.find("after " + std::to_string(cap) + " iterations " +
                           std::string(C::traits::cap_diagnosis[0])) != std::string::npos);
    for (const std::string_view part : C::traits::cap_diagnosis) {
        CAPTURE(part);
        CHECK(r.diagnosis.find(part) != std::string::npos);
    }
    CHECK(max_abs_gradient<T>(q, x) == r.max_force);
}

TEST_CASE_TEMPLATE("contract: invalid parameters throw std::invalid_argument before any evaluation",
                   C, GRANVOX_MINIMIZER_CASES) {
    using M = typename C::policy;
    using T = typename C::scalar;
    using params = typename M::template params<T>;
    const std::string label = C::label();
    CAPTURE(label);
    problems::quadratic<T> q(4, T(10), 1);
    problems::poisoned<problems::quadratic<T>> p{q, 1'000'000, -1, 0, {}}; // counts evaluations
    dof_vector<T> x = dof_vector<T>::Zero(4);

    std::vector<std::pair<const char*, params>> invalid = C::traits::template invalid_params<T>();
    // The settings every minimiser shares.
    invalid.emplace_back("force_tol = -1", settings<M, T>(T(-1)));
    invalid.emplace_back("force_tol = NaN", settings<M, T>(std::numeric_limits<T>::quiet_NaN()));
    invalid.emplace_back("max_iterations = -1", settings<M, T>(T(1e-14), -1));
    for (const auto& item : invalid) {
        CAPTURE(item.first);
        CHECK_THROWS_AS(M::minimize(p, x, item.second), std::invalid_argument);
    }
    dof_vector<T> wrong = dof_vector<T>::Zero(3);
    CHECK_THROWS_WITH_AS(M::minimize(p, wrong, {}), doctest::Contains("3 components"),
                         std::invalid_argument);
    CHECK(p.calls == 0);
    CHECK((x.array() == T(0)).all());

    // The control: the same objective and the valid defaults (capped at 0 steps) do not throw.
    const auto r = M::minimize(p, x, settings<M, T>(T(1e-14), 0));
    CHECK(r.stat == status::max_iterations);
    CHECK(r.iterations == 0);
    CHECK(p.calls == 1);
}

TEST_CASE_TEMPLATE("contract: a scene templated on the minimizer policy converges with the "
                   "defaults",
                   M, GRANVOX_MINIMIZERS) {
    problems::contact_ring<double> ring(24, 18);
    dof_vector<double> x = ring.start(0.2, 11);
    const auto r = relax<M>(ring, x);
    CAPTURE(M::name);
    CHECK(r.stat == status::converged);
    CHECK(r.max_force <= 1e-14);
}

TEST_CASE_TEMPLATE("contract: x keeps its storage whatever the number of steps", M,
                   GRANVOX_MINIMIZERS) {
    CAPTURE(M::name);
    // The minimizers swap buffers internally; the caller's vector must get its own back.
    problems::quadratic<double> q(20, 100, 4);
    for (const long cap : {1L, 2L, 3L, 10L, 11L}) {
        // Far from x* (entries in [-1, 1)): no minimiser converges within 11 steps.
        dof_vector<double> x = dof_vector<double>::Constant(20, 10);
        const double* data = x.data();
        typename M::template params<double> prm;
        prm.max_iterations = cap;
        const auto r = M::minimize(q, x, prm);
        CAPTURE(cap);
        CHECK(r.iterations == cap);
        CHECK(x.data() == data);
        CHECK(x.size() == 20);
        dof_vector<double> g(20);
        CHECK(q.energy_gradient(x, g) == r.energy);
    }
    // Also when the objective throws: x is the last state before the failed evaluation.
    for (const long at : {4L, 5L}) {
        throwing t{q, at};
        dof_vector<double> x = dof_vector<double>::Ones(20);
        const double* data = x.data();
        CHECK_THROWS_WITH(M::minimize(t, x, {}), "objective failed");
        CHECK(x.data() == data);
        CHECK(x.allFinite());
    }
}

TEST_CASE_TEMPLATE("contract: a converged start takes no step; no degrees of freedom converge at "
                   "once",
                   M, GRANVOX_MINIMIZERS) {
    CAPTURE(M::name);
    problems::quadratic<double> q(5, 10, 2);
    dof_vector<double> x = q.x_star;
    const auto r = M::minimize(q, x, {});
    CHECK(r.stat == status::converged);
    CHECK(r.iterations == 0);
    CHECK(r.evaluations == 1);
    CHECK(r.max_force == 0); // exactly: x - x* is exactly 0
    CHECK(r.diagnosis.empty());
    CHECK(bitwise_equal<double>(x, q.x_star));

    problems::contact_ring<double> empty(0, 0);
    dof_vector<double> none(0);
    const auto r0 = M::minimize(empty, none, {});
    CHECK(r0.stat == status::converged);
    CHECK(r0.iterations == 0);
    CHECK(r0.energy == 0);
}

// ---------------------------------------------------------------------------------------------
// 3. The run-time choice: minimize::choice, run, relaxer and method_names
// ---------------------------------------------------------------------------------------------

TEST_CASE_TEMPLATE("minimize::run with a choice runs the chosen policy", C,
                   GRANVOX_MINIMIZER_CASES) {
    using M = typename C::policy;
    using T = typename C::scalar;
    const std::string label = C::label();
    CAPTURE(label);
    problems::quadratic<T> q(50, T(1e4), 7);
    const dof_vector<T> x0 = random_start<T>(50, 3);
    choice<T> c;
    c.which = C::traits::which;
    c.force_tol = T(1e-14);
    c.max_iterations = C::traits::cap / 2; // none converges
    c.dt0 = T(1) / 10;

    // The settings reach the policy's parameters.
    const auto prm = c.template params<M>();
    CHECK(prm.force_tol == c.force_tol);
    CHECK(prm.max_iterations == c.max_iterations);
    if constexpr (C::traits::uses_dt0)
        CHECK(prm.dt0 == c.dt0);

    // Bit-identical to the policy called directly, through run() and through relaxer().
    dof_vector<T> x_direct = x0, x_run = x0, x_relax = x0;
    const auto r_direct = M::minimize(q, x_direct, prm);
    const auto r_run = run(q, x_run, c);
    const auto r_relax = relaxer(c)(q, x_relax);
    REQUIRE(r_direct.stat == status::max_iterations);
    check_same_result(r_run, r_direct);
    check_same_result(r_relax, r_direct);
    CHECK(bitwise_equal<T>(x_run, x_direct));
    CHECK(bitwise_equal<T>(x_relax, x_direct));

    // The comparison tells the minimisers apart: every other choice ends elsewhere.
    for (std::size_t k = 0; k < std::tuple_size_v<policies>; ++k) {
        choice<T> other = c;
        other.which = static_cast<method>(k);
        if (other.which == c.which)
            continue;
        CAPTURE(method_names.name(other.which));
        dof_vector<T> y = x0;
        run(q, y, other);
        CHECK(!bitwise_equal<T>(y, x_direct));
    }

    // dt0 reaches the FIRE variants and nothing else.
    choice<T> slower = c;
    slower.dt0 = T(1) / 20;
    dof_vector<T> y = x0;
    run(q, y, slower);
    if constexpr (C::traits::uses_dt0)
        CHECK(!bitwise_equal<T>(y, x_direct));
    else
        CHECK(bitwise_equal<T>(y, x_direct));

    // A default choice leaves the shared settings at the policy's own defaults.
    const auto from_default = choice<T>{}.template params<M>();
    const typename M::template params<T> defaults;
    CHECK(from_default.force_tol == defaults.force_tol);
    CHECK(from_default.max_iterations == defaults.max_iterations);
    if constexpr (C::traits::uses_dt0)
        CHECK(from_default.dt0 == defaults.dt0);
}

TEST_CASE_TEMPLATE("method_names parses each policy's name", M, GRANVOX_MINIMIZERS) {
    constexpr method which = contract_traits<M>::which;
    static_assert(
        std::is_same_v<std::tuple_element_t<static_cast<std::size_t>(which), policies>, M>,
        "method names the policies in their order");
    CAPTURE(M::name);
    CHECK(method_names.parse(M::name) == which);
    CHECK(method_names.name(which) == M::name);
    CHECK_THROWS_AS(method_names.parse(upper(M::name)), std::invalid_argument);
    CHECK_THROWS_AS(method_names.parse(std::string(M::name) + " "), std::invalid_argument);
    CHECK_THROWS_AS(method_names.parse(std::string(M::name) + "_"), std::invalid_argument);
}

TEST_CASE("method_names refuses other names; run refuses an unknown method") {
    static_assert(std::tuple_size_v<policies> == 4);
    CHECK(method_names.choices() == "fire2 | fire | lbfgs | newton");
    CHECK(method_names.expected() == "fire2, fire, lbfgs or newton");
    // The original FIRE was named fire_original before choice.hpp: that name is gone.
    CHECK_THROWS_WITH_AS(method_names.parse("fire_original"),
                         "unknown minimiser 'fire_original' (expected fire2, fire, lbfgs or "
                         "newton)",
                         std::invalid_argument);
    for (const char* bad : {"", "FIRE", "fire1", "bfgs", "l-bfgs", "lbfgs2"}) {
        CAPTURE(bad);
        CHECK_THROWS_AS(method_names.parse(bad), std::invalid_argument);
    }

    problems::quadratic<double> q(4, 10, 1);
    problems::poisoned<problems::quadratic<double>> p{q, 1'000'000, -1, 0, {}};
    dof_vector<double> x = dof_vector<double>::Zero(4);
    choice<double> c;
    c.which = static_cast<method>(std::tuple_size_v<policies>);
    CHECK_THROWS_WITH_AS(run(p, x, c), doctest::Contains("unknown minimiser"),
                         std::invalid_argument);
    CHECK(p.calls == 0);
}

// ---------------------------------------------------------------------------------------------
// 4. FIRE 2.0 and the original FIRE only
// ---------------------------------------------------------------------------------------------

TEST_CASE_TEMPLATE("FIRE 2.0 reproduces hand-computed steps on a 1D quadratic", T, double,
                   long double) {
    // U = x^2 / 2, x0 = 1, dt0 = 1/2, N_delay = 1, other parameters the paper's. By hand:
    // step 1: v = 0 so P = 0 <= 0; i = 1 is inside the initial delay, so dt, alpha stay;
    //         half step back is a no-op (v = 0). Kick v = dt F = -1/2, drift x = 1 - 1/4 = 3/4.
    // step 2: P = F.v = (-3/4)(-1/2) > 0, N_P+ = 1, not > N_delay. v = -1/2 - 3/8 = -7/8,
    //         x = 3/4 - 7/16 = 5/16 (an explicit Euler drift would give 1/2).
    // step 3: P > 0, N_P+ = 2 > 1: dt = 11/20, alpha = 99/400. v = -7/8 - (11/20)(5/16) =
    //         -67/64, x = 5/16 - (11/20)(67/64) = -337/1280.
    // step 4: F = 337/1280 opposes v: P < 0, past the delay: dt = 11/40, alpha = 1/4; half step
    //         back with the new dt: x = -337/1280 + (11/80)(67/64); v = 0; kick with the force of
    //         step 3 (no re-evaluation): v = (11/40)(337/1280), x += (11/40) v
    //         = -203623/2048000. (1D mixing is the identity: v is parallel to F after the kick.)
    recorded_quadratic<T> q{dof_vector<T>::Constant(1, T(1)), {}};
    dof_vector<T> x = dof_vector<T>::Constant(1, T(1));
    fire2_params<T> prm;
    prm.dt0 = T(1) / 2;
    prm.N_delay = 1;
    prm.max_iterations = 4;
    const auto r = fire2(q, x, prm);
    CHECK(r.stat == status::max_iterations);
    REQUIRE(q.xs.size() == 5);
    const T expected[] = {T(1), T(3) / 4, T(5) / 16, T(-337) / 1280, T(-203623) / 2048000};
    for (int j = 0; j < 5; ++j) {
        CAPTURE(j);
        CHECK(close<T>(q.xs[static_cast<std::size_t>(j)][0], expected[j], T(4e-16)));
    }
    CHECK(x[0] == q.xs.back()[0]);
}

TEST_CASE_TEMPLATE("FIRE 2.0 and FIRE reproduce reference steps on a 2D quadratic", T, double,
                   long double) {
    // U = (x^2 + 4 y^2) / 2 from (1, 1), dt0 = 1/4, N_delay = 1 (FIRE 2.0) / N_min = 1 (FIRE).
    // In 2D the mixing is not the identity, so these steps pin down where it happens and which
    // |v| it uses. Reference values: the algorithms of fire.hpp restated in 40-digit arithmetic
    // (mpmath). FIRE 2.0: step 1 is uphill (P = 0) inside the delay, steps 2 and 3 downhill
    // (dt grows to 0.275 at step 3), step 4 uphill (dt = 0.1375, half step back), step 5
    // downhill. Mixing with |v| taken before the kick (as in LAMMPS) would give
    // (0.82746376090343920, 0.36038403489100543) after step 2.
    const long double fire2_ref[5][2] = {
        {0.9375L, 0.75L},
        {0.81282925811324288404L, 0.31355362596237722893L},
        {0.58150009852978510072L, -0.24542699520255864038L},
        {0.62833840218782079699L, -0.087121423399131175874L},
        {0.60375103273654270568L, -0.064137664809083066132L},
    };
    // The original FIRE halves dt already at step 1 (P = 0), mixes before the P test and has
    // no half step back.
    const long double fire_ref[5][2] = {
        {0.984375L, 0.9375L},
        {0.95329593937251604583L, 0.81642500713339446032L},
        {0.90065143020025517651L, 0.62161946646285207641L},
        {0.82038759232617286075L, 0.35100398411290940839L},
        {0.70268902050481218114L, 0.017363315145093031427L},
    };
    for (const bool original : {false, true}) {
        CAPTURE(original ? fire_original_policy::name : fire2_policy::name);
        recorded_quadratic<T> q{dof_vector<T>(2), {}};
        q.k << T(1), T(4);
        dof_vector<T> x = dof_vector<T>::Ones(2);
        if (!original) {
            fire2_params<T> prm;
            prm.dt0 = T(1) / 4;
            prm.N_delay = 1;
            prm.max_iterations = 5;
            fire2(q, x, prm);
        } else {
            fire_params<T> prm;
            prm.dt0 = T(1) / 4;
            prm.N_min = 1;
            prm.max_iterations = 5;
            fire_original(q, x, prm);
        }
        REQUIRE(q.xs.size() == 6);
        for (std::size_t j = 1; j <= 5; ++j)
            for (Eigen::Index c = 0; c < 2; ++c) {
                CAPTURE(j);
                CAPTURE(c);
                const T ref = T(original ? fire_ref[j - 1][c] : fire2_ref[j - 1][c]);
                CAPTURE(q.xs[j][c] - ref);
                // Relative to the size of the state (components pass through 0).
                CHECK(close<T>(q.xs[j][c], ref, T(2e-15), T(1)));
            }
    }
}

TEST_CASE_TEMPLATE("FIRE 2.0 with the paper defaults does not stall above 1e-12", T, double,
                   long double) {
    // Problem (a) started so close to x* that the initial max force is ~1e-11: below the
    // floors (1e-10, 1e-20 on |F|^2) that degrade FIRE to damped dynamics. It must still reach
    // 1e-14, in about the number of steps of a start at the same relative distance.
    problems::quadratic<T> q(50, T(1e4), 7);
    const dof_vector<T> d = random_start<T>(50, 9);
    dof_vector<T> x = q.x_star + T(1e-11) * d;
    const T f0 = max_abs_gradient<T>(q, x);
    CHECK(f0 < T(1e-11));
    CHECK(f0 > T(1e-13));
    fire2_params<T> prm; // paper defaults, force_tol 1e-14
    const auto r = fire2(q, x, prm);
    CHECK(r.stat == status::converged);
    CHECK(r.max_force <= T(1e-14));
    // Same relative reduction (f0 -> f0 * 1e-3) from far away.
    dof_vector<T> y = q.x_star + d;
    prm.force_tol = max_abs_gradient<T>(q, y) * T(1e-14) / f0;
    const auto far = fire2(q, y, prm);
    REQUIRE(far.stat == status::converged);
    CHECK(r.iterations <= 2 * far.iterations + 100);
}

TEST_CASE_TEMPLATE("FIRE 2.0 stops after N_P_negative_max uphill steps in a row", T, double,
                   long double) {
    // dt_min = 2 is too large for the curvature 1 at the bottom of the well: every step
    // overshoots (P <= 0), forever, without blowing up.
    bounded_force_well<T> w{3};
    dof_vector<T> x = dof_vector<T>::Constant(3, T(0.5));
    fire2_params<T> prm;
    prm.dt0 = 100;
    prm.N_P_negative_max = 50;
    const auto r = fire2(w, x, prm);
    CHECK(r.stat == status::stalled);
    CAPTURE(r.diagnosis);
    CHECK(r.diagnosis.find("51 consecutive steps with P = F.v <= 0") == 0);
    CHECK(r.iterations < 200);
    // 0 disables the criterion: then the cap ends it.
    prm.N_P_negative_max = 0;
    prm.max_iterations = 300;
    x.setConstant(T(0.5));
    CHECK(fire2(w, x, prm).stat == status::max_iterations);
}

TEST_CASE_TEMPLATE("contract: every minimiser stops as stalled at the round-off limit, with "
                   "its default stall test, long before the cap",
                   M, GRANVOX_MINIMIZERS) {
    // 256 grains, |x| up to 96: one ulp of a position (1.4e-14) moves a force by more than
    // 1e-14, so the criterion is out of reach in double (the 2D N = 4096 jamming that ran 1e7
    // FIRE steps at max force 2.8e-14 met the same floor). Each minimiser must end as stalled
    // with a diagnosis, never at the iteration cap. (Double only: that floor is the spacing of
    // doubles at |x| = 96.)
    CAPTURE(M::name);
    problems::contact_ring<double> ring(256, 192);
    dof_vector<double> x = ring.start(0.2, 11);
    typename M::template params<double> prm;
    prm.max_iterations = 10'000'000;
    const auto r = M::minimize(ring, x, prm);
    CAPTURE(r.diagnosis);
    CHECK(r.max_force < 1e-12);
    CHECK(r.iterations < 500'000);
    if constexpr (std::is_same_v<M, newton_policy>) {
        // Damped Newton, whose steps solve for the balance of every bond at once, finds a
        // representable state below the criterion here (max force 7.1e-15): converged, and
        // otherwise stalled, never the cap.
        CHECK((r.stat == status::converged || r.stat == status::stalled));
        if (r.stat == status::converged)
            return;
    }
    CHECK(r.stat == status::stalled);
    CHECK(r.max_force > prm.force_tol);
    CHECK(r.longest_stagnation > 0);
    if (r.diagnosis.find("stalled: no progress in ") == 0) // the stall test ended it
        CHECK(r.longest_stagnation == prm.max_stagnation + 1);
    if constexpr (!std::is_same_v<M, newton_policy>) {
        // Its window, stated in the parameters, is what ends it: a window of 0 disables the
        // test, and then the cap does (FIRE's uphill-step limit and L-BFGS's line search may
        // not end a run at this floor).
        dof_vector<double> y = ring.start(0.2, 11);
        prm.max_stagnation = 0;
        prm.max_iterations = r.iterations + 2000;
        const auto capped = M::minimize(ring, y, prm);
        if (r.diagnosis.find("stalled: no progress in ") == 0)
            CHECK(capped.stat == status::max_iterations);
    }
}

TEST_CASE_TEMPLATE("FIRE's stall window widens with the degrees of freedom", M, fire2_policy,
                   fire_original_policy) {
    // The ring of the contract above, where round-off keeps max |g_i| above 1e-14: with the
    // uphill-step limit off, the stall test alone ends the run, after exactly its window
    // max(max_stagnation, stagnation_per_dof * dof) of iterations without progress.
    problems::contact_ring<double> ring(256, 192);
    typename M::template params<double> prm;
    if constexpr (requires { prm.N_P_negative_max; })
        prm.N_P_negative_max = 0;
    prm.max_stagnation = 1000;
    for (const long per_dof : {20L, 2L, 0L}) {
        CAPTURE(per_dof);
        prm.stagnation_per_dof = per_dof;
        const long window = std::max(1000L, per_dof * long(ring.dof()));
        dof_vector<double> x = ring.start(0.2, 11);
        const auto r = M::minimize(ring, x, prm);
        CAPTURE(r.diagnosis);
        REQUIRE(r.stat == status::stalled);
        CHECK(r.diagnosis.find("stalled: no progress in " + std::to_string(window + 1)) == 0);
        CHECK(r.longest_stagnation == window + 1);
    }
    prm.stagnation_per_dof = -1;
    dof_vector<double> x = ring.start(0.2, 11);
    CHECK_THROWS_AS(M::minimize(ring, x, prm), std::invalid_argument);
}

TEST_CASE("stall test: progress is a new lowest max force or an energy decrease beyond noise") {
    detail::stagnation<double> s;
    s.reset(1.0, 1e-3);
    CHECK(s.stagnant(1.0, 1e-3, 1e-12) == 1);         // neither lower
    CHECK(s.stagnant(1.0 - 1e-13, 2e-3, 1e-12) == 2); // energy lower, but within the noise
    CHECK(s.stagnant(1.0, 0.9e-3, 1e-12) == 0);       // a new lowest max force
    CHECK(s.stagnant(1.0, 1e-3, 1e-12) == 1);
    CHECK(s.stagnant(1.0 - 1e-11, 1e-3, 1e-12) == 0); // an energy decrease beyond the noise
    CHECK(s.stagnant(1.0, 1e-3, 1e-12) == 1);
    CHECK(s.stagnant(1.0, 1e-3, 1e-12) == 2);
    CHECK(s.longest() == 2);
    CHECK(s.diagnosis(7).find("stalled: no progress in 2 iterations") == 0);
}

// ---------------------------------------------------------------------------------------------
// 5. L-BFGS only
// ---------------------------------------------------------------------------------------------

TEST_CASE_TEMPLATE("L-BFGS accepted steps satisfy the strong Wolfe conditions", T, double,
                   long double) {
    // Far from the minimum (energies well above round-off) every accepted step must satisfy
    // U(a) <= U(0) + c1 a U'(0) and |U'(a)| <= c2 |U'(0)| exactly as in N&W.
    // Iterate k is the result of a run capped at k iterations (the runs are deterministic).
    problems::rosenbrock<T> rb(10);
    lbfgs_params<T> prm;
    dof_vector<T> prev = rb.start(), g0(10), g1(10);
    for (long k = 1; k <= 30; ++k) {
        dof_vector<T> xk = rb.start();
        prm.max_iterations = k;
        REQUIRE(lbfgs(rb, xk, prm).stat == status::max_iterations);
        const T u0 = rb.energy_gradient(prev, g0);
        const T u1 = rb.energy_gradient(xk, g1);
        const dof_vector<T> s = xk - prev;
        // d is parallel to s with a > 0: U'(0) = g0.s / a, U'(a) = g1.s / a.
        CAPTURE(k);
        CHECK(g0.dot(s) < T(0));
        CHECK(u1 <= u0 + prm.c1 * g0.dot(s));
        CHECK(std::abs(g1.dot(s)) <= prm.c2 * std::abs(g0.dot(s)));
        prev = xk;
    }
}

TEST_CASE_TEMPLATE("L-BFGS reaches 1e-14 from an initial max force of 1e-11", T, double,
                   long double) {
    problems::quadratic<T> q(50, T(1e4), 7);
    dof_vector<T> x = q.x_star + T(1e-11) * random_start<T>(50, 9);
    CHECK(max_abs_gradient<T>(q, x) < T(1e-11));
    const auto r = lbfgs(q, x);
    CHECK(r.stat == status::converged);
    CHECK(r.max_force <= T(1e-14));
}

TEST_CASE_TEMPLATE("L-BFGS: a failed line search resets, retries steepest descent, then stalls", T,
                   double, long double) {
    problems::quadratic<T> q(10, T(100), 1);
    SUBCASE("wrong gradient from the start: steepest descent fails") {
        lying_gradient<problems::quadratic<T>> p{q, 0};
        dof_vector<T> x = random_start<T>(10, 2);
        const dof_vector<T> x0 = x;
        const auto r = lbfgs(p, x);
        CHECK(r.stat == status::stalled);
        CHECK(r.iterations == 0);
        CAPTURE(r.diagnosis);
        CHECK(r.diagnosis.find("line search failed at iteration 1 (steepest descent: ") == 0);
        CHECK(bitwise_equal<T>(x, x0)); // no step was accepted
    }
    SUBCASE("wrong gradient later: the L-BFGS direction fails, then steepest descent") {
        lying_gradient<problems::quadratic<T>> p{q, 12};
        dof_vector<T> x = random_start<T>(10, 2);
        const auto r = lbfgs(p, x);
        CHECK(r.stat == status::stalled);
        CHECK(r.iterations > 1);
        CAPTURE(r.diagnosis);
        CHECK(r.diagnosis.find("L-BFGS direction: ") != std::string::npos);
        CHECK(r.diagnosis.find("after a history reset, steepest descent: ") != std::string::npos);
    }
}

TEST_CASE("L-BFGS stalls at the round-off limit (double)") {
    // 10D Rosenbrock from (-1.2, 1, ..., 1) ends in the local minimum near x_0 = -1, where the
    // double lattice keeps max |g_i| at ~4e-14 > 1e-14: the run ends as stalled.
    // (Double only: that floor is the double lattice; long double's is 2048 times finer.)
    problems::rosenbrock<double> rb(10);
    dof_vector<double> x = dof_vector<double>::Ones(10);
    x[0] = -1.2;
    const auto r = lbfgs(rb, x);
    CHECK(r.stat == status::stalled);
    CAPTURE(r.diagnosis);
    CHECK(r.max_force < 1e-12);
    CHECK(r.iterations < 5000);
}

// ---------------------------------------------------------------------------------------------
// 6. Damped Newton only, and the test problems' Hessians
// ---------------------------------------------------------------------------------------------

namespace {

/// H e_k against the central difference of the gradient along e_k, every column: the largest
/// deviation relative to the largest entry of H.
template <class T, class P>
T hessian_error(P& p, const dof_vector<T>& x, T h) {
    const Eigen::Index n = x.size();
    const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> H = p.hessian(x).toDense();
    dof_vector<T> gp(n), gm(n);
    T err = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
        dof_vector<T> xp = x, xm = x;
        xp[k] += h;
        xm[k] -= h;
        p.energy_gradient(xp, gp);
        p.energy_gradient(xm, gm);
        err = std::max(err, ((gp - gm) / (T(2) * h) - H.col(k)).template lpNorm<Eigen::Infinity>());
    }
    return err / H.template lpNorm<Eigen::Infinity>();
}

/// U = sum_i (x_i^2 - 1)^2: minima at x_i = +-1, negative curvature 12 x_i^2 - 4 < 0 for
/// |x_i| < 1/sqrt(3).
struct double_well {
    using scalar = double;
    Eigen::Index n;
    Eigen::Index dof() const { return n; }
    double energy_gradient(const dof_vector<double>& x, dof_vector<double>& g) const {
        double u = 0;
        for (Eigen::Index i = 0; i < n; ++i) {
            const double b = x[i] * x[i] - 1;
            u += b * b;
            g[i] = 4 * x[i] * b;
        }
        return u;
    }
    Eigen::SparseMatrix<double> hessian(const dof_vector<double>& x) const {
        Eigen::SparseMatrix<double> h(n, n);
        for (Eigen::Index i = 0; i < n; ++i)
            h.insert(i, i) = 12 * x[i] * x[i] - 4;
        return h;
    }
};

} // namespace

TEST_CASE("the test problems' Hessians agree with finite differences of their gradients") {
    problems::quadratic<double> q(12, 1e3, 3);
    CHECK(hessian_error<double>(q, random_start<double>(12, 1), 1e-5) < 1e-9);
    problems::rosenbrock<double> rb(6);
    CHECK(hessian_error<double>(rb, random_start<double>(6, 2), 1e-5) < 1e-8);
    problems::contact_ring<double> ring(10, 8);
    const dof_vector<double> x = ring.start(0.05, 4); // every bond closed, no gap near 1
    CHECK(hessian_error<double>(ring, x, 1e-6) < 1e-8);
    double_well w{5};
    CHECK(hessian_error<double>(w, random_start<double>(5, 3), 1e-5) < 1e-8);
}

TEST_CASE_TEMPLATE("Newton: a full step lands on the minimum of a quadratic", T, double,
                   long double) {
    problems::quadratic<T> q(50, T(1e4), 7);
    dof_vector<T> x = random_start<T>(50, 3);
    newton_params<T> prm;
    prm.max_step = 100; // no cap: the first step is the exact Newton step
    const auto r = newton(q, x, prm);
    CHECK(r.stat == status::converged);
    CHECK(r.iterations <= 2); // the step, and at most one more: the damping 1e-10 max H_ii
                              // leaves mu / lambda_min ~ 1e-6 of the softest mode's error
    CHECK(r.evaluations == r.iterations + 1);
    CHECK((x - q.x_star).template lpNorm<Eigen::Infinity>() <= T(1e-12));
}

TEST_CASE("Newton: an indefinite Hessian raises the damping; the run ends in a minimum") {
    // From x_i = 0.1 every direction has negative curvature: H + mu I must be shifted past 3.88
    // before it factorises, and the steps go downhill to x_i = 1 (the sign of the start).
    double_well w{4};
    dof_vector<double> x = dof_vector<double>::Constant(4, 0.1);
    x[2] = -0.3;
    const auto r = newton(w, x);
    CHECK(r.stat == status::converged);
    CHECK(r.max_force <= 1e-14);
    CHECK(std::abs(x[0] - 1) < 1e-14);
    CHECK(std::abs(x[2] + 1) < 1e-14);
    CHECK(r.iterations < 30);
}

TEST_CASE("Newton: a wrong gradient stalls with a diagnosis, x untouched") {
    problems::quadratic<double> q(10, 100, 1);
    lying_gradient<problems::quadratic<double>> p{q, 0}; // uphill from the start
    dof_vector<double> x = random_start<double>(10, 2);
    const dof_vector<double> x0 = x;
    newton_params<double> prm;
    prm.polish = false; // FIRE on a wrong gradient would climb
    const auto r = newton(p, x, prm);
    CHECK(r.stat == status::stalled);
    CHECK(r.iterations == 0);
    CAPTURE(r.diagnosis);
    // Every step is uphill: the damping grows until the step vanishes below the resolution of
    // x, once more from the smallest damping, and the steps stop there...
    CHECK(r.diagnosis.find("the step is below the resolution of x at iteration 1") == 0);
    CHECK(bitwise_equal<double>(x, x0));
    // ...or, with fewer tries allowed, when they run out.
    prm.max_retries = 5;
    const auto few = newton(p, x, prm);
    CAPTURE(few.diagnosis);
    CHECK(few.stat == status::stalled);
    CHECK(few.diagnosis.find("no acceptable step after 5 tries at iteration 1") == 0);
    CHECK(bitwise_equal<double>(x, x0));
}

/// The quadratic with a useless Hessian (NaN everywhere): the Newton steps stop at once.
struct nan_hessian {
    using scalar = double;
    problems::quadratic<double>& inner;
    Eigen::Index dof() const { return inner.dof(); }
    double energy_gradient(const dof_vector<double>& x, dof_vector<double>& g) {
        return inner.energy_gradient(x, g);
    }
    Eigen::SparseMatrix<double> hessian(const dof_vector<double>& x) const {
        Eigen::SparseMatrix<double> h = inner.hessian(x);
        for (Eigen::Index k = 0; k < h.nonZeros(); ++k)
            h.valuePtr()[k] = std::numeric_limits<double>::quiet_NaN();
        return h;
    }
};

TEST_CASE("Newton: when its steps stall, FIRE 2.0 finishes (polish), unless asked not to") {
    problems::quadratic<double> q(10, 100, 1);
    nan_hessian p{q};
    const dof_vector<double> x0 = random_start<double>(10, 2);
    newton_params<double> prm;
    prm.polish = false;
    dof_vector<double> x = x0;
    const auto stalled = newton(p, x, prm);
    CHECK(stalled.stat == status::stalled);
    CHECK(stalled.iterations == 0);
    CHECK(stalled.evaluations == 1); // no step got as far as an evaluation
    CHECK(stalled.diagnosis.find("non-finite Hessian at iteration 1") == 0);
    CHECK(bitwise_equal<double>(x, x0));

    prm.polish = true;
    const auto r = newton(p, x, prm);
    CHECK(r.stat == status::converged);
    CHECK(r.max_force <= 1e-14);
    CHECK(r.diagnosis.empty());
    // The result counts FIRE's steps: those of FIRE 2.0 alone from the same start, with the
    // one evaluation of the stalled Newton start on top.
    dof_vector<double> y = x0;
    fire2_params<double> f;
    const auto alone = fire2(q, y, f);
    CHECK(r.iterations == alone.iterations);
    CHECK(r.evaluations == alone.evaluations + 1);
    CHECK(bitwise_equal<double>(x, y));

    // The polish has its own cap: the stalled start, then at most polish_iterations FIRE steps.
    prm.polish_iterations = 3;
    dof_vector<double> z = x0;
    const auto capped = newton(p, z, prm);
    CHECK(capped.stat == status::max_iterations);
    CHECK(capped.iterations == 3);
    CAPTURE(capped.diagnosis);
    CHECK(capped.diagnosis.find("Newton: non-finite Hessian at iteration 1") == 0);
    CHECK(capped.diagnosis.find("; then FIRE 2.0: max force ") != std::string::npos);
}

/// U = k x^2 / 2 with k = 1e4 and a NaN Hessian: FIRE 2.0's first steps (dt = 0.1) overshoot,
/// dt^2 k = 100, and raise the force.
struct stiff_spring {
    using scalar = double;
    static constexpr double k = 1e4;
    Eigen::Index dof() const { return 1; }
    double energy_gradient(const dof_vector<double>& x, dof_vector<double>& g) const {
        g = k * x;
        return k * x.squaredNorm() / 2;
    }
    Eigen::SparseMatrix<double> hessian(const dof_vector<double>&) const {
        Eigen::SparseMatrix<double> h(1, 1);
        h.insert(0, 0) = std::numeric_limits<double>::quiet_NaN();
        return h;
    }
};

TEST_CASE("Newton: a polish that ends with larger forces leaves x where the Newton steps stopped") {
    stiff_spring p;
    dof_vector<double> x = dof_vector<double>::Constant(1, 1e-3);
    const dof_vector<double> x0 = x;
    newton_params<double> prm;
    prm.polish_iterations = 2;
    const auto r = newton(p, x, prm);
    CAPTURE(r.diagnosis);
    CHECK(r.stat == status::max_iterations);
    CHECK(r.iterations == 2);
    CHECK(r.diagnosis.find("; x is back where the Newton steps stopped") != std::string::npos);
    CHECK(bitwise_equal<double>(x, x0));
    dof_vector<double> g(1);
    CHECK(r.energy == p.energy_gradient(x0, g)); // the energy and force at the returned x
    CHECK(r.max_force == std::abs(g[0]));
    // FIRE 2.0 alone from there does end higher after 2 steps: the restore was needed.
    dof_vector<double> y = x0;
    fire2_params<double> f;
    f.max_iterations = 2;
    CHECK(fire2(p, y, f).max_force > 10);
}

TEST_CASE("minimize::run refuses newton on an objective without a Hessian") {
    by_ref p;
    dof_vector<long double> x = dof_vector<long double>::Ones(2);
    choice<long double> c;
    c.which = method::newton;
    CHECK_THROWS_WITH_AS(run(p, x, c),
                         doctest::Contains("newton needs an objective with a Hessian"),
                         std::invalid_argument);
    c.which = method::lbfgs;
    CHECK(run(p, x, c).converged());
}
