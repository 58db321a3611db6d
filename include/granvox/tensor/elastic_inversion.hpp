/// @file elastic_inversion.hpp  The elastic tensor from measurements along a few directions: the
/// inverse problem the paper ends on (docs/ANISOTROPY.md, "From measurements back to C"), for
/// D = 2 and 3.
///
/// C is a symmetric V x V Voigt matrix (engineering shear strains), P = V (V + 1) / 2 unknowns
/// (3D 21, 2D 6), fitted as its Kelvin vector (kelvin.hpp), in which the Euclidean norm is the
/// tensor norm. Two kinds of data:
///
///  - Wave moduli rho v^2 of the D modes, fastest first, along K directions n_k: the eigenvalues
///    of the Christoffel matrix Gamma(n) = C_ijkl n_j n_l (waves.hpp), nonlinear in C. With K the
///    Kelvin matrix of C, the modulus of the mode with unit polarisation p is the quadratic form
///        rho v^2 = p . Gamma(n) p = w^T K w,   w = the Kelvin strain of sym(p n^T) (kelvin_dyad),
///    so its derivative with respect to the Kelvin vector of C is quadratic_form_row(w) (a
///    simple eigenvalue). Two relations are linear in C for every C: the sum of the D moduli is
///    tr Gamma(n) = sum_i w_i^T K w_i with w_i that of sym(e_i n^T), and the P modulus is the
///    largest eigenvalue, at least the longitudinal modulus M(n) = a^T K a (a that of n n^T) and
///    equal to it up to terms of second order in the anisotropy. The fit starts from the
///    least-squares solution of these relations (where they do not determine C, the one nearest
///    the isotropic tensor of the mean P and S moduli), then minimises the relative residuals
///        r = (rho v^2_fit - rho v^2_measured) / s,  s = max(|measured|, 1e-3 rms(measured))
///    by Levenberg-Marquardt (Eigen's unsupported module: MINPACK's lmder) with this exact
///    Jacobian, from the linear start, from the isotropic tensor and from `starts - 2` seeded
///    perturbations of the linear start, and keeps the best (of equally good fits, the first
///    start's). A modulus given as NaN is not measured (a lab that sees only the P wave). Where
///    the data are fewer than P, rows 1e-6 (x - x_start) / rms(x_start) keep the problem well
///    posed and pick the fit nearest the start.
///  - Young's moduli E(n_k) and shear moduli G(n_k, m_k), m_k perpendicular to n_k
///    (directional.hpp): 1/E = a^T L a and 1/G = b^T L b, with L = K^-1 the Kelvin compliance and
///    a, b the Kelvin stresses of n n^T and n m^T + m n^T, are linear in L, so the fit of L is one
///    linear least-squares problem, with no local minima, on the relative residuals
///    E a^T L a - 1 and G b^T L b - 1 (the relative errors of E and G to first order); C is the
///    Voigt form of L^-1.
///
/// The data determine C where the Jacobian of the residuals with respect to the P unknowns has
/// full rank at the fit (`determined`); K D >= P is necessary (3D: K >= 7 directions, 2D: 3).
/// Full rank makes C locally unique, not globally: wave moduli along a few directions can be
/// fitted to round-off by two different tensors, which the wave fit reports (`alternatives`).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <boost/random/normal_distribution.hpp>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "granvox/core/parameter_error.hpp"
#include "granvox/tensor/directional.hpp"
#include "granvox/tensor/kelvin.hpp"
#include "granvox/tensor/random.hpp"
#include "granvox/tensor/voigt.hpp"
#include "granvox/tensor/waves.hpp"

namespace granvox {

/// The unknowns of a fit: the Kelvin vector of C (kelvin.hpp), whose Euclidean norm is the
/// tensor norm, so that "nearest" and "perturbation" do not depend on the frame.
template <int D>
using fit_vector = kelvin_vector<D, double>;

/// The Kelvin vector of a Voigt matrix (engineering shear), and back.
template <int D>
fit_vector<D> fit_vector_of(const voigt_matrix<D, double>& C) {
    return kelvin_to_vector<D, double>(to_kelvin<D, double>(C));
}

template <int D>
voigt_matrix<D, double> voigt_of(const fit_vector<D>& x) {
    return from_kelvin<D, double>(vector_to_kelvin<D, double>(x));
}

/// The Kelvin components of sym(u v^T), (t_ii, sqrt 2 t_ij): a strain's or a stress's alike
/// (the Voigt stress dyad_stress with its shears weighted).
template <int D>
voigt_vector<D, double> kelvin_dyad(const vec<D, double>& u, const vec<D, double>& v) {
    voigt_vector<D, double> k = dyad_stress<D>(u, v);
    for (int m = 0; m < voigt_size<D>; ++m)
        k[m] *= kelvin_weight<D, double>(m);
    return k;
}

/// The row r with r . kelvin_to_vector(K) = v^T K v for every symmetric Kelvin matrix K. With v
/// the Kelvin strain of sym(p n^T), v^T K v is the wave modulus p . Gamma(n) p of C (K =
/// to_kelvin(C)); with v the Kelvin stress of n n^T, v^T K^-1 v is 1/E(n).
template <int D>
fit_vector<D> quadratic_form_row(const voigt_vector<D, double>& v) {
    fit_vector<D> r;
    int k = 0;
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = m; n < voigt_size<D>; ++n)
            r[k++] = m == n ? v[m] * v[m] : std::sqrt(2.0) * v[m] * v[n];
    return r;
}

/// K directions spread over the half sphere, for measurements (a direction and its opposite give
/// the same moduli): 3D the upper half of a Fibonacci spiral of 2K (direction_samples), 2D the
/// angles k pi / K.
template <int D>
std::vector<vec<D, double>> measurement_directions(int K) {
    auto n = direction_samples<D>(D == 3 ? 2 * K : K);
    n.resize(std::size_t(K));
    return n;
}

/// Wave moduli rho v^2 measured along K directions (any length, not zero), the D modes fastest
/// first (P, S1, S2; 2D P, S); NaN marks a modulus not measured.
template <int D>
struct wave_measurements {
    std::vector<vec<D, double>> directions;
    std::vector<std::array<double, D>> moduli;
};

/// Young's moduli along directions and shear moduli in planes (n, m), m perpendicular to n.
template <int D>
struct modulus_measurements {
    std::vector<vec<D, double>> young_directions;
    std::vector<double> young;
    std::vector<std::array<vec<D, double>, 2>> shear_planes; ///< (n, m)
    std::vector<double> shear;
};

namespace detail {

/// A number as a message shows it (%g).
inline std::string number_text(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

} // namespace detail

/// The exact wave moduli rho v^2 of a known tensor C along the directions n, at mass density 1
/// (synthetic data: examples, tests, studies).
template <int D>
wave_measurements<D> wave_measurements_of(const voigt_matrix<D, double>& C,
                                          const std::vector<vec<D, double>>& n) {
    wave_measurements<D> m;
    m.directions = n;
    for (const auto& d : n) {
        const auto modes = wave_modes<D>(C, d, 1.0);
        std::array<double, D> a;
        for (int k = 0; k < D; ++k)
            a[std::size_t(k)] = modes[std::size_t(k)].modulus;
        m.moduli.push_back(a);
    }
    return m;
}

/// The exact Young's moduli of a known tensor C along the directions n, and its shear moduli in
/// the planes of each n and the D - 1 axes perpendicular to it (frame_of(n, perpendicular(n))).
/// Throws std::invalid_argument for a singular C.
template <int D>
modulus_measurements<D> modulus_measurements_of(const voigt_matrix<D, double>& C,
                                                const std::vector<vec<D, double>>& n) {
    const voigt_matrix<D, double> S = directional_compliance<D>(C);
    modulus_measurements<D> m;
    for (const auto& d : n) {
        m.young_directions.push_back(d);
        m.young.push_back(young_modulus<D>(S, d));
        const mat<D, double> F = frame_of<D>(d, perpendicular<D>(d));
        for (int c = 1; c < D; ++c) {
            const vec<D, double> t = F.col(c);
            m.shear_planes.push_back({d, t});
            m.shear.push_back(shear_modulus<D>(S, d, t));
        }
    }
    return m;
}

/// The settings of the wave fit.
struct inversion_options {
    int starts = 24;            ///< the linear start, the isotropic one, starts - 2 perturbed
    double perturbation = 0.3;  ///< relative size of the perturbations of the linear start
    std::uint64_t seed = 1;     ///< of the perturbations
    int max_evaluations = 2000; ///< residual evaluations per start

    void check() const {
        if (starts < 1)
            throw parameter_error("{starts} must be >= 1, got " + std::to_string(starts));
        if (!(perturbation >= 0) || !std::isfinite(perturbation))
            throw parameter_error("{perturbation} must be >= 0 and finite, got " +
                                  detail::number_text(perturbation));
        if (max_evaluations < 1)
            throw parameter_error("{max_evaluations} must be >= 1, got " +
                                  std::to_string(max_evaluations));
    }
};

/// A fitted tensor and how well the data hold it.
template <int D>
struct elastic_fit {
    voigt_matrix<D, double> C; ///< the fit (NaN if the fitted compliance is singular)
    double rms_residual = 0;   ///< sqrt(mean r^2) over the measurements, r relative
    int measured = 0;          ///< the measurements used
    int rank = 0;              ///< of the Jacobian with respect to the P unknowns at the fit
    bool determined = false;   ///< rank == P: the data fix C
    bool invertible = true;    ///< (moduli fit) the fitted compliance has an inverse
    int starts = 1;            ///< (wave fit) the starts tried
    int best_start = 0;        ///< 0 linear, 1 isotropic, >= 2 perturbed
    long evaluations = 0;      ///< (wave fit) residual evaluations over all starts
    /// (wave fit) starts that end at another tensor (|C_s - C| > 1e-6 |C|, tensor norm) fitting as
    /// well (rms residual within 1 % + 1e-12 of the best): the data do not single out C.
    int alternatives = 0;
    double alternative_difference = 0; ///< the largest |C_s - C| / |C| of those (tensor norm)
};

namespace detail {

/// The numerical rank of J (columns scaled to unit norm, then a column-pivoted QR at 1e-9).
inline int scaled_rank(Eigen::MatrixXd J) {
    for (Eigen::Index c = 0; c < J.cols(); ++c)
        if (const double n = J.col(c).norm(); n > 0)
            J.col(c) /= n;
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J);
    qr.setThreshold(1e-9);
    return int(qr.rank());
}

template <int D>
vec<D, double> unit_direction(const vec<D, double>& n, std::size_t k, const char* what) {
    if (!n.allFinite() || !(n.norm() > 0))
        throw std::invalid_argument(std::string(what) + " " + std::to_string(k) +
                                    " is zero or not finite");
    return n.normalized();
}

/// The wave data flattened: one residual per measured modulus.
template <int D>
struct wave_rows {
    std::vector<vec<D, double>> n; ///< unit directions, one per measured modulus
    std::vector<int> mode;         ///< 0 = P, ...
    std::vector<double> value, scale;
    double floor = 0; ///< the smallest scale: 1e-3 rms(measured)
    int rows = 0;
    double mean_p = 0, mean_s = 0;
    int count_p = 0, count_s = 0;
};

template <int D>
wave_rows<D> flatten(const wave_measurements<D>& m) {
    if (m.directions.size() != m.moduli.size())
        throw std::invalid_argument("wave data: " + std::to_string(m.directions.size()) +
                                    " directions but " + std::to_string(m.moduli.size()) +
                                    " sets of moduli");
    wave_rows<D> w;
    double sum2 = 0;
    for (std::size_t k = 0; k < m.directions.size(); ++k) {
        const vec<D, double> n = unit_direction<D>(m.directions[k], k, "wave direction");
        for (int a = 0; a < D; ++a) {
            const double v = m.moduli[k][std::size_t(a)];
            if (std::isnan(v))
                continue;
            if (!std::isfinite(v))
                throw std::invalid_argument("wave modulus " + std::to_string(a) + " of direction " +
                                            std::to_string(k) + " is not finite");
            w.n.push_back(n);
            w.mode.push_back(a);
            w.value.push_back(v);
            sum2 += v * v;
            (a == 0 ? w.mean_p : w.mean_s) += v;
            ++(a == 0 ? w.count_p : w.count_s);
        }
    }
    w.rows = int(w.value.size());
    if (w.rows == 0)
        throw std::invalid_argument("wave data: no modulus measured");
    w.floor = 1e-3 * std::sqrt(sum2 / w.rows);
    if (!(w.floor > 0))
        throw std::invalid_argument("wave data: every modulus measured is 0");
    for (const double v : w.value)
        w.scale.push_back(std::max(std::abs(v), w.floor));
    w.mean_p = w.count_p ? w.mean_p / w.count_p : 0;
    w.mean_s = w.count_s ? w.mean_s / w.count_s : 0;
    return w;
}

/// The isotropic tensor of the mean P and S moduli (mu = M/3 where no S wave is measured; M =
/// 3 mu where no P wave is).
template <int D>
voigt_matrix<D, double> isotropic_start(const wave_rows<D>& w) {
    const double M = w.count_p ? w.mean_p : 3 * w.mean_s;
    const double mu = w.count_s ? w.mean_s : M / 3;
    return isotropic_tensor<D, double>(M - 2 * mu, mu);
}

/// The linear start: the least-squares solution, nearest x_iso, of tr Gamma(n) = sum of the
/// measured moduli (directions with all D measured) and M(n) = P modulus.
template <int D>
fit_vector<D> linear_start(const wave_measurements<D>& m, const wave_rows<D>& w,
                           const fit_vector<D>& x_iso) {
    constexpr int P = independent_constants<D>;
    std::vector<fit_vector<D>> rows;
    std::vector<double> rhs;
    for (std::size_t k = 0; k < m.directions.size(); ++k) {
        const vec<D, double> n = m.directions[k].normalized();
        const auto& v = m.moduli[k];
        if (!std::isnan(v[0])) {
            const double s = std::max(std::abs(v[0]), w.floor);
            rows.push_back(quadratic_form_row<D>(kelvin_dyad<D>(n, n)) / s);
            rhs.push_back(v[0] / s);
        }
        if (std::none_of(v.begin(), v.end(), [](double x) { return std::isnan(x); })) {
            fit_vector<D> r = fit_vector<D>::Zero();
            double sum = 0, s = 0;
            for (int i = 0; i < D; ++i) {
                r += quadratic_form_row<D>(kelvin_dyad<D>(vec<D, double>::Unit(i), n));
                sum += v[std::size_t(i)];
                s += std::max(std::abs(v[std::size_t(i)]), w.floor);
            }
            rows.push_back(r / s);
            rhs.push_back(sum / s);
        }
    }
    Eigen::MatrixXd A(Eigen::Index(rows.size()), P);
    Eigen::VectorXd b(Eigen::Index(rows.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) {
        A.row(Eigen::Index(r)) = rows[r].transpose();
        b[Eigen::Index(r)] = rhs[r];
    }
    if (rows.empty())
        return x_iso;
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
    return x_iso + fit_vector<D>(cod.solve(b - A * x_iso));
}

/// The residuals and Jacobian of the wave fit, for Eigen's Levenberg-Marquardt.
template <int D>
struct wave_functor : Eigen::DenseFunctor<double> {
    const wave_rows<D>* w;
    fit_vector<D> anchor;     ///< the start, for the rows that pick the nearest fit
    double anchor_weight = 0; ///< 0 where the data are at least P
    int anchored = 0;

    wave_functor(const wave_rows<D>& rows, const fit_vector<D>& start)
        : Eigen::DenseFunctor<double>(
              independent_constants<D>,
              rows.rows + (rows.rows < independent_constants<D> ? independent_constants<D> : 0)),
          w(&rows), anchor(start) {
        if (rows.rows < independent_constants<D>) {
            anchored = independent_constants<D>;
            const double rms = start.norm() / std::sqrt(double(independent_constants<D>));
            anchor_weight = rms > 0 ? 1e-6 / rms : 1e-6;
        }
    }

    /// The eigen-decomposition of Gamma along each row's direction, and per row the modulus of
    /// its mode and the derivative row w w^T.
    template <class Each>
    void modes(const InputType& x, Each&& each) const {
        const voigt_matrix<D, double> C = voigt_of<D>(x);
        for (int r = 0; r < w->rows; ++r) {
            // Rows of one direction are adjacent: decompose once per direction (by the
            // iterative solver: the closed form loses accuracy in eigenvectors of nearly equal
            // eigenvalues, as at acoustic axes and near-isotropic fits).
            const Eigen::SelfAdjointEigenSolver<mat<D, double>> eig(
                christoffel<D>(C, w->n[std::size_t(r)]));
            const int first = r;
            for (; r < w->rows && w->n[std::size_t(r)] == w->n[std::size_t(first)]; ++r) {
                const int col = D - 1 - w->mode[std::size_t(r)];
                each(r, eig.eigenvalues()[col], vec<D, double>(eig.eigenvectors().col(col)));
            }
            --r;
        }
    }

    int operator()(const InputType& x, ValueType& f) const {
        modes(x, [&](int r, double value, const vec<D, double>&) {
            f[r] = (value - w->value[std::size_t(r)]) / w->scale[std::size_t(r)];
        });
        if (anchored)
            f.tail(anchored) = anchor_weight * (x - anchor);
        return 0;
    }

    int df(const InputType& x, JacobianType& J) const {
        J.setZero();
        modes(x, [&](int r, double, const vec<D, double>& p) {
            J.row(r) = quadratic_form_row<D>(kelvin_dyad<D>(p, w->n[std::size_t(r)])).transpose() /
                       w->scale[std::size_t(r)];
        });
        if (anchored)
            J.bottomRows(anchored).diagonal().setConstant(anchor_weight);
        return 0;
    }
};

} // namespace detail

/// The tensor whose wave moduli along the measured directions best match the measurements
/// (the file's text: linear start, Levenberg-Marquardt from o.starts starts; of the fits within
/// 1 % + 1e-12 of the smallest rms residual, the first start's is kept).
/// Throws parameter_error for bad options, std::invalid_argument for bad data (a zero or
/// non-finite direction, an infinite modulus, no modulus measured, lengths that differ),
/// std::runtime_error where no start ends at a finite residual.
template <int D>
elastic_fit<D> fit_wave_moduli(const wave_measurements<D>& m, const inversion_options& o = {}) {
    o.check();
    const detail::wave_rows<D> w = detail::flatten<D>(m);
    const fit_vector<D> x_iso = fit_vector_of<D>(detail::isotropic_start<D>(w));
    const fit_vector<D> x_lin = detail::linear_start<D>(m, w, x_iso);
    std::mt19937_64 rng(o.seed);
    boost::random::normal_distribution<double> normal(0.0, 1.0);
    const double size = x_lin.norm() / std::sqrt(double(independent_constants<D>));
    elastic_fit<D> best;
    best.measured = w.rows;
    best.starts = o.starts;
    long evaluations = 0;
    double smallest = std::numeric_limits<double>::infinity(); // rms residual over the starts
    std::vector<std::pair<double, fit_vector<D>>> ends;
    for (int s = 0; s < o.starts; ++s) {
        fit_vector<D> start = s == 1 ? x_iso : x_lin;
        if (s >= 2)
            for (int k = 0; k < independent_constants<D>; ++k)
                start[k] += o.perturbation * size * normal(rng);
        detail::wave_functor<D> f(w, start);
        Eigen::LevenbergMarquardt<detail::wave_functor<D>> lm(f);
        lm.setMaxfev(o.max_evaluations);
        lm.setFtol(1e-15);
        lm.setXtol(1e-15);
        lm.setGtol(0);
        Eigen::VectorXd x = start;
        lm.minimize(x);
        evaluations += lm.nfev();
        Eigen::VectorXd r(f.values());
        f(x, r);
        const double rms = std::sqrt(r.head(w.rows).squaredNorm() / w.rows);
        ends.emplace_back(rms, x);
        smallest = std::min(smallest, rms);
    }
    best.evaluations = evaluations;
    if (!std::isfinite(smallest))
        throw std::runtime_error("wave fit: no start gave a finite residual");
    // Fits within 1 % + 1e-12 of the smallest residual are equally good: the first start among
    // them (the linear estimate where it is one) is taken, the others that differ are
    // alternatives.
    const double as_good = 1.01 * smallest + 1e-12;
    std::size_t first = 0;
    while (!(ends[first].first <= as_good))
        ++first;
    best.best_start = int(first);
    best.rms_residual = ends[first].first;
    const fit_vector<D>& best_x = ends[first].second;
    best.C = voigt_of<D>(best_x);
    for (const auto& [rms, x] : ends) {
        const double d = relative_difference(x, best_x); // in the tensor norm
        if (rms <= as_good && d > 1e-6) {
            ++best.alternatives;
            best.alternative_difference = std::max(best.alternative_difference, d);
        }
    }
    detail::wave_functor<D> f(w, best_x);
    typename detail::wave_functor<D>::JacobianType J(f.values(), independent_constants<D>);
    f.df(best_x, J);
    best.rank = detail::scaled_rank(J.topRows(w.rows));
    best.determined = best.rank == independent_constants<D>;
    return best;
}

/// The tensor whose Young's and shear moduli along the measured directions best match the
/// measurements (one linear least-squares fit of the compliance; the file's text). Throws
/// std::invalid_argument for bad data (a zero or non-finite direction, m not perpendicular to n
/// within 1e-6, a modulus zero or not finite, lengths that differ, nothing measured).
template <int D>
elastic_fit<D> fit_engineering_moduli(const modulus_measurements<D>& m) {
    if (m.young_directions.size() != m.young.size())
        throw std::invalid_argument("Young's moduli: " + std::to_string(m.young_directions.size()) +
                                    " directions but " + std::to_string(m.young.size()) +
                                    " values");
    if (m.shear_planes.size() != m.shear.size())
        throw std::invalid_argument("shear moduli: " + std::to_string(m.shear_planes.size()) +
                                    " planes but " + std::to_string(m.shear.size()) + " values");
    constexpr int P = independent_constants<D>;
    const Eigen::Index rows = Eigen::Index(m.young.size() + m.shear.size());
    if (rows == 0)
        throw std::invalid_argument("modulus data: nothing measured");
    Eigen::MatrixXd A(rows, P);
    Eigen::Index r = 0;
    auto add = [&](double value, const voigt_vector<D, double>& u, const char* what,
                   std::size_t k) {
        if (!std::isfinite(value) || value == 0)
            throw std::invalid_argument(std::string(what) + " " + std::to_string(k) +
                                        " is zero or not finite");
        A.row(r++) = value * quadratic_form_row<D>(u).transpose();
    };
    for (std::size_t k = 0; k < m.young.size(); ++k) {
        const vec<D, double> n =
            detail::unit_direction<D>(m.young_directions[k], k, "Young's modulus direction");
        add(m.young[k], kelvin_dyad<D>(n, n), "Young's modulus", k);
    }
    for (std::size_t k = 0; k < m.shear.size(); ++k) {
        const vec<D, double> n =
            detail::unit_direction<D>(m.shear_planes[k][0], k, "shear plane normal");
        const vec<D, double> t =
            detail::unit_direction<D>(m.shear_planes[k][1], k, "shear direction");
        if (std::abs(n.dot(t)) > 1e-6)
            throw std::invalid_argument(
                "shear plane " + std::to_string(k) +
                ": m is not perpendicular to n (n.m = " + detail::number_text(n.dot(t)) + ")");
        add(m.shear[k], voigt_vector<D, double>(2 * kelvin_dyad<D>(n, t)), "shear modulus", k);
    }
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(rows);
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
    const fit_vector<D> x = cod.solve(ones);
    elastic_fit<D> fit;
    fit.measured = int(rows);
    fit.rms_residual = std::sqrt((A * x - ones).squaredNorm() / double(rows));
    fit.rank = detail::scaled_rank(A);
    fit.determined = fit.rank == P;
    // x is the Kelvin vector of the Kelvin compliance L = K^-1 (1/E = v^T L v, v the Kelvin stress
    // of n n^T); C = from_kelvin(L^-1), symmetrised.
    voigt_matrix<D, double> K;
    fit.invertible = compliance<D, double>(vector_to_kelvin<D, double>(x), K);
    if (fit.invertible)
        fit.C = from_kelvin<D, double>(voigt_matrix<D, double>((K + K.transpose()) / 2));
    else
        fit.C.setConstant(std::numeric_limits<double>::quiet_NaN());
    return fit;
}

} // namespace granvox
