/// @file minimize_problems.hpp  Objectives with known minima for testing and benchmarking the
/// minimizers: an ill-conditioned quadratic, the Rosenbrock function, a ring of one-sided harmonic
/// contacts, and a wrapper that turns an objective non-finite after k evaluations. Each gives its
/// Hessian too (hessian(x), both triangles), for the second-order minimiser.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "granvox/minimize/objective.hpp"

namespace granvox::minimize::problems {

/// A uniform deviate in [0, 1) from the top 53 bits of one draw: the same on every platform.
inline double uniform01(std::mt19937_64& rng) {
    return static_cast<double>(rng() >> 11) * 0x1p-53;
}

/// U = 1/2 (x - x*)^T A (x - x*) with A = Q diag(lambda) Q^T, Q a random rotation and lambda
/// log-spaced from lambda_max / condition to lambda_max. Evaluated in the eigenbasis,
/// U = 1/2 sum_k lambda_k z_k^2 with z = Q^T (x - x*), g = Q (lambda z), so U has no cancellation
/// and is accurate relative to itself down to the minimum U = 0.
template <class T>
struct quadratic {
    using scalar = T;
    Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> Q;
    dof_vector<T> lambda, x_star;
    dof_vector<T> e, z; ///< work vectors

    /// n-dimensional, x* with entries in [-1, 1); rotated = false keeps A diagonal.
    quadratic(Eigen::Index n, T condition, std::uint64_t seed, bool rotated = true,
              T lambda_max = T(1))
        : Q(n, n), lambda(n), x_star(n), e(n), z(n) {
        using std::pow;
        std::mt19937_64 rng(seed);
        if (rotated) {
            Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> M(n, n);
            for (Eigen::Index j = 0; j < n; ++j)
                for (Eigen::Index i = 0; i < n; ++i)
                    M(i, j) = T(uniform01(rng)) - T(0.5);
            Q = Eigen::HouseholderQR<decltype(M)>(M).householderQ();
        } else {
            Q.setIdentity();
        }
        for (Eigen::Index k = 0; k < n; ++k)
            lambda[k] =
                lambda_max * (n > 1 ? pow(condition, T(k) / T(n - 1) - T(1)) : T(1)); // [1/c, 1]
        for (Eigen::Index k = 0; k < n; ++k)
            x_star[k] = T(2) * T(uniform01(rng)) - T(1);
    }

    Eigen::Index dof() const { return x_star.size(); }
    T lambda_min() const { return lambda.minCoeff(); }

    T energy_gradient(const dof_vector<T>& x, dof_vector<T>& g) {
        e = x - x_star;
        z.noalias() = Q.transpose() * e;
        T u = 0;
        for (Eigen::Index k = 0; k < z.size(); ++k)
            u += lambda[k] * z[k] * z[k];
        z.array() *= lambda.array();
        g.noalias() = Q * z;
        return u / T(2);
    }

    /// A = Q diag(lambda) Q^T.
    Eigen::SparseMatrix<T> hessian(const dof_vector<T>&) const {
        const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> A =
            Q * lambda.asDiagonal() * Q.transpose();
        return A.sparseView();
    }
};

/// The Rosenbrock function, chained over n >= 2 coordinates:
/// U = sum_{i < n-1} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2, minimum U = 0 at x = (1, ..., 1)
/// (for n >= 4 there is also a local minimum near x_0 = -1). n = 2 is the classic banana.
/// The Hessian at the minimum has lambda_max ~ 1000 (n = 2: 1001.6): one ulp of x_{i+1} near 1
/// (2.2e-16) changes dU/dx_{i+1} by 4.4e-14, so in double max |g_i| <= 1e-14 holds only where
/// x_{i+1} - x_i^2 rounds to exactly 0 (the minimizer must land on that lattice line).
template <class T>
struct rosenbrock {
    using scalar = T;
    Eigen::Index n;

    explicit rosenbrock(Eigen::Index n_) : n(n_) {}
    Eigen::Index dof() const { return n; }

    /// The standard start (-1.2, 1, -1.2, 1, ...) (More, Garbow & Hillstrom 1981, problem 21).
    dof_vector<T> start() const {
        dof_vector<T> x = dof_vector<T>::Ones(n);
        for (Eigen::Index i = 0; i < n; i += 2)
            x[i] = T(-12) / T(10);
        return x;
    }

    T energy_gradient(const dof_vector<T>& x, dof_vector<T>& g) {
        g.setZero();
        T u = 0;
        for (Eigen::Index i = 0; i + 1 < n; ++i) {
            const T b = x[i + 1] - x[i] * x[i];
            const T a = T(1) - x[i];
            u += T(100) * b * b + a * a;
            g[i] += T(-400) * x[i] * b - T(2) * a;
            g[i + 1] += T(200) * b;
        }
        return u;
    }

    /// Tridiagonal: d2/dx_i^2 = 1200 x_i^2 - 400 x_{i+1} + 2 (+ 200 from the previous term),
    /// d2/dx_i dx_{i+1} = -400 x_i.
    Eigen::SparseMatrix<T> hessian(const dof_vector<T>& x) const {
        std::vector<Eigen::Triplet<T>> t;
        for (Eigen::Index i = 0; i + 1 < n; ++i) {
            t.emplace_back(i, i, T(1200) * x[i] * x[i] - T(400) * x[i + 1] + T(2));
            t.emplace_back(i + 1, i + 1, T(200));
            t.emplace_back(i, i + 1, T(-400) * x[i]);
            t.emplace_back(i + 1, i, T(-400) * x[i]);
        }
        Eigen::SparseMatrix<T> h(n, n);
        h.setFromTriplets(t.begin(), t.end());
        return h;
    }
};

/// N grains on a ring of length L < N (unit diameters), nearest neighbours in contact through
/// U = sum_bonds 1/2 (1 - r)^2 for r < 1 (0 otherwise), r = x_{i+1} - x_i and
/// r = x_0 + L - x_{N-1} across the seam. The minimum is equal spacing r = L/N (unique up to a
/// translation), with U = N/2 (1 - L/N)^2.
template <class T>
struct contact_ring {
    using scalar = T;
    Eigen::Index N;
    T L;

    contact_ring(Eigen::Index N_, T L_) : N(N_), L(L_) {}
    Eigen::Index dof() const { return N; }

    T min_energy() const { return T(N) / T(2) * (T(1) - L / T(N)) * (T(1) - L / T(N)); }

    /// Equal spacing centred on 0, every position moved by amplitude * U(-1, 1).
    dof_vector<T> start(T amplitude, std::uint64_t seed) const {
        std::mt19937_64 rng(seed);
        dof_vector<T> x(N);
        for (Eigen::Index i = 0; i < N; ++i)
            x[i] =
                (T(i) - T(N) / T(2)) * (L / T(N)) + amplitude * (T(2) * T(uniform01(rng)) - T(1));
        return x;
    }

    /// Gap r of bond i (between grain i and grain i + 1 mod N).
    T gap(const dof_vector<T>& x, Eigen::Index i) const {
        return i + 1 < N ? x[i + 1] - x[i] : x[0] + L - x[N - 1];
    }

    T energy_gradient(const dof_vector<T>& x, dof_vector<T>& g) {
        g.setZero();
        T u = 0;
        for (Eigen::Index i = 0; i < N; ++i) {
            const T overlap = T(1) - gap(x, i);
            if (overlap > T(0)) {
                u += overlap * overlap / T(2);
                g[i] += overlap;                     // dU/dx_i = (1 - r)
                g[i + 1 < N ? i + 1 : 0] -= overlap; // dU/dx_j = -(1 - r)
            }
        }
        return u;
    }

    /// Each closed bond adds [[1, -1], [-1, 1]] on its two grains (singular: the translation).
    Eigen::SparseMatrix<T> hessian(const dof_vector<T>& x) const {
        std::vector<Eigen::Triplet<T>> t;
        for (Eigen::Index i = 0; i < N; ++i)
            if (T(1) - gap(x, i) > T(0)) {
                const Eigen::Index j = i + 1 < N ? i + 1 : 0;
                t.emplace_back(i, i, T(1));
                t.emplace_back(j, j, T(1));
                t.emplace_back(i, j, T(-1));
                t.emplace_back(j, i, T(-1));
            }
        Eigen::SparseMatrix<T> h(N, N);
        h.setFromTriplets(t.begin(), t.end());
        return h;
    }
};

/// Wraps an objective and makes every evaluation after the first `finite_evaluations` return a
/// NaN: in the energy (component < 0) or in gradient component `component`.
template <objective P>
struct poisoned {
    using scalar = typename P::scalar;
    P& inner;
    long finite_evaluations;
    Eigen::Index component = -1;
    long calls = 0;
    dof_vector<scalar> last_finite_x; ///< x of the last finite evaluation

    Eigen::Index dof() const { return static_cast<Eigen::Index>(inner.dof()); }

    scalar energy_gradient(const dof_vector<scalar>& x, dof_vector<scalar>& g) {
        scalar u = inner.energy_gradient(x, g);
        if (++calls <= finite_evaluations) {
            last_finite_x = x;
            return u;
        }
        constexpr scalar nan = std::numeric_limits<scalar>::quiet_NaN();
        if (component < 0)
            return nan;
        g[component] = nan;
        return u;
    }

    /// The inner Hessian (never poisoned: the energy and gradient decide).
    Eigen::SparseMatrix<scalar> hessian(const dof_vector<scalar>& x) const requires
        requires(const P& q, const dof_vector<scalar>& y) {
        q.hessian(y);
    }
    { return inner.hessian(x); }
};

} // namespace granvox::minimize::problems
