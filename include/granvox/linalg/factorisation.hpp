/// @file factorisation.hpp  The sparse symmetric factorisations behind linear response and the
/// damped Newton minimiser.
///
/// - simplicial: Eigen's SimplicialLDLT with AMD ordering. Any scalar type (long double for
///   references), and an LDL^T of an indefinite matrix, so negative pivots are counted.
/// - supernodal: CHOLMOD's supernodal LL^T (SuiteSparse, through Eigen/CholmodSupport), built
///   when granvox is configured with CHOLMOD (GRANVOX_HAVE_CHOLMOD). double only; it runs dense
///   BLAS-3 kernels on the supernodes, so it is as fast as the BLAS behind it (OpenBLAS: 2-3x
///   faster than simplicial on 3D Hessians; the reference BLAS: slower). An LL^T exists only for
///   a positive definite matrix: when it fails, linear_response() falls back to simplicial,
///   which then counts the zero and negative pivots.
/// - automatic: supernodal where it is built, the scalar is double and the matrix is large
///   enough to gain (docs/BENCHMARKS.md, bench_moduli); simplicial otherwise.
/// Both expose compute(lower triangle) -> bool, pivots() (D of LDL^T, diag(L)^2 of LL^T, in
/// the factor's own order) and solve(dense block).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#if defined(GRANVOX_HAVE_CHOLMOD)
#include <Eigen/CholmodSupport>
#endif

#include "granvox/core/enum_names.hpp"

namespace granvox::linalg {

/// Which factorisation of the Hessian linear_response() uses.
enum class factorisation { automatic, simplicial, supernodal };

inline constexpr enum_names<factorisation, 3> factorisation_names{
    "factorisation",
    {{{factorisation::automatic, "automatic"},
      {factorisation::simplicial, "simplicial"},
      {factorisation::supernodal, "supernodal"}}}};

inline std::string_view to_string(factorisation f) {
    return factorisation_names.name(f);
}

/// Parses "automatic", "simplicial" or "supernodal"; throws std::invalid_argument otherwise.
inline factorisation parse_factorisation(std::string_view s) {
    return factorisation_names.parse(s);
}

/// Whether the supernodal factorisation is built for scalar T.
template <class T>
inline constexpr bool have_supernodal =
#if defined(GRANVOX_HAVE_CHOLMOD)
    std::is_same_v<T, double>;
#else
    false;
#endif

/// The inertia read off the LDL^T pivots or the eigenvalues d of a symmetric matrix: `zero`
/// counts the d_k with |d_k| <= tol max_k |d_k| (zero to round-off), `negative` the negative ones
/// beyond them. One rule for linear response, its dense fallback and the condensed tessellations.
struct inertia {
    long zero = 0, negative = 0;
};

template <class V>
inertia count_inertia(const V& d, typename V::Scalar tol) {
    using S = typename V::Scalar;
    using std::abs;
    S big = 0;
    for (Eigen::Index k = 0; k < d.size(); ++k)
        big = std::max(big, S(abs(d[k])));
    inertia out;
    for (Eigen::Index k = 0; k < d.size(); ++k) {
        if (abs(d[k]) <= tol * big)
            ++out.zero;
        else if (d[k] < S(0))
            ++out.negative;
    }
    return out;
}

/// Eigen's SimplicialLDLT with AMD ordering.
template <class T>
class simplicial_factor {
  public:
    using vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;

    /// Factorises the symmetric matrix given by its lower triangle; false at an exactly zero
    /// pivot (Eigen stops there).
    bool compute(const Eigen::SparseMatrix<T>& lower) {
        ldlt_.setShift(T(0));
        ldlt_.compute(lower);
        return ldlt_.info() == Eigen::Success;
    }
    /// The same in two steps, for several shifts of one matrix (damped Newton): the ordering and
    /// the symbolic factorisation of the lower triangle's pattern once (analyse), then the
    /// numerical LDL^T of lower + shift I (factorise; false at an exactly zero pivot), for a matrix
    /// of the pattern analysed last. The shift needs no stored diagonal.
    void analyse(const Eigen::SparseMatrix<T>& lower) { ldlt_.analyzePattern(lower); }
    bool factorise(const Eigen::SparseMatrix<T>& lower, T shift) {
        ldlt_.setShift(shift);
        ldlt_.factorize(lower);
        return ldlt_.info() == Eigen::Success;
    }
    vector pivots() const { return ldlt_.vectorD(); }
    template <class M>
    M solve(const M& b) const {
        return ldlt_.solve(b);
    }
    static constexpr std::string_view name() { return "simplicial"; }

  private:
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<T>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
};

#if defined(GRANVOX_HAVE_CHOLMOD)
/// CHOLMOD's supernodal LL^T (double). The factor's diagonal is read from its supernodes, as
/// Eigen's own logDeterminant() does.
class supernodal_factor
    : private Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> {
    using base = Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower>;

  public:
    using vector = Eigen::VectorXd;

    /// CHOLMOD prints "not positive definite" to stderr by default; the caller handles it.
    supernodal_factor() { base::cholmod().print = 0; }

    /// false when the matrix is not positive definite (CHOLMOD stops at the first
    /// non-positive pivot).
    bool compute(const Eigen::SparseMatrix<double>& lower) {
        base::compute(lower);
        return base::info() == Eigen::Success && m_cholmodFactor->is_super;
    }
    vector pivots() const {
        const auto* f = m_cholmodFactor;
        vector d(Eigen::Index(f->n));
        const auto* x = static_cast<const double*>(f->x);
        const auto* super = static_cast<const int*>(f->super);
        const auto* pi = static_cast<const int*>(f->pi);
        const auto* px = static_cast<const int*>(f->px);
        Eigen::Index k = 0;
        for (std::size_t s = 0; s < f->nsuper; ++s) {
            const int ncols = super[s + 1] - super[s];
            const int nrows = pi[s + 1] - pi[s];
            for (int j = 0; j < ncols; ++j, ++k) {
                const double l = x[px[s] + j * (nrows + 1)];
                d[k] = l * l;
            }
        }
        return d;
    }
    template <class M>
    M solve(const M& b) const {
        return base::solve(b);
    }
    static constexpr std::string_view name() { return "supernodal"; }
};
#endif

} // namespace granvox::linalg
