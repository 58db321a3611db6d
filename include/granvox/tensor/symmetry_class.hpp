/// @file symmetry_class.hpp  The closest tensor of each elastic symmetry class, with its axes
/// optimised over rotations (Moakher and Norris 2006; docs/ANISOTROPY.md, "Closest symmetric
/// tensors"), and the distance to each class as a measure of anisotropy, for D = 2 and 3.
///
/// In the Kelvin vector space (tensor/kelvin.hpp) the tensors of a symmetry class with given
/// axes form a linear subspace: those unchanged by the class's generating rotations (and, in 2D,
/// a mirror). Its orthogonal projector P is found once per class, as the null space of
/// sum_g (T_g - 1)^T (T_g - 1) over the generators' actions T_g; its dimension is the class's
/// number of constants (a test checks 2, 3, 5, 6, 6, 9, 13, 21 in 3D and 2, 3, 4, 6 in 2D). With
/// the axes given by a rotation Q (columns: the class's x, y, z axes in the lab frame), the closest
/// tensor of the class in the Frobenius norm of C_ijkl is
///   C_class = Q . P(Q^T . C),     distance = |C - C_class| / |C|,
/// minimised over Q: screened on 1000 Haar-random rotations (2D: 180 angles in [0, pi)), the
/// identity, the
/// eigenframes of the dilatational and Voigt tensors C_ijkk and C_ikjk (with their axes permuted)
/// and the axes found for the more symmetric classes (class_transfers), then refined by Newton
/// searches with the exact derivatives of class_objective (tensor/rotation_search.hpp) from up to
/// 20 of the best candidates that differ. Against an exhaustive search (10^4 rotations, 80 Newton
/// searches) it missed the optimum in 1 of 900 3D class searches, by 0.3 %
/// (bench_elastic_analysis, docs/BENCHMARKS.md). The isotropic projection needs no search (it is
/// the isotropic part of the harmonic decomposition) and the triclinic (2D: oblique) class holds
/// every tensor.
///
/// Canonical axes: cubic along the cube edges; hexagonal (transversely isotropic), tetragonal and
/// trigonal with the main axis along z, trigonal with a 2-fold axis along x; orthorhombic 2-fold
/// axes along x, y, z; monoclinic 2-fold axis along z. 2D: square and rectangular with mirror
/// lines along x and y.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/enum_names.hpp"
#include "granvox/tensor/kelvin.hpp"
#include "granvox/tensor/rotation_search.hpp"

namespace granvox {

/// The elastic symmetry classes: 3D isotropic ... triclinic, 2D isotropic, square, rectangular,
/// oblique.
enum class symmetry_class {
    isotropic,
    cubic,
    hexagonal,
    tetragonal,
    trigonal,
    orthorhombic,
    monoclinic,
    triclinic,
    square,
    rectangular,
    oblique,
};

inline constexpr enum_names<symmetry_class, 11> symmetry_class_names{
    "symmetry class",
    {{{symmetry_class::isotropic, "isotropic"},
      {symmetry_class::cubic, "cubic"},
      {symmetry_class::hexagonal, "hexagonal"},
      {symmetry_class::tetragonal, "tetragonal"},
      {symmetry_class::trigonal, "trigonal"},
      {symmetry_class::orthorhombic, "orthorhombic"},
      {symmetry_class::monoclinic, "monoclinic"},
      {symmetry_class::triclinic, "triclinic"},
      {symmetry_class::square, "square"},
      {symmetry_class::rectangular, "rectangular"},
      {symmetry_class::oblique, "oblique"}}}};

inline std::string_view to_string(symmetry_class c) {
    return symmetry_class_names.name(c);
}

/// One symmetry class of dimension D: its generators in canonical axes and its number of
/// independent constants.
template <int D>
struct symmetry_class_info {
    symmetry_class id;
    int constants;
    std::vector<mat<D, double>> generators;
};

/// The classes of dimension D, most symmetric first (by number of constants; tetragonal and
/// trigonal, both 6, in that order).
template <int D>
const std::vector<symmetry_class_info<D>>& symmetry_classes() {
    using C = symmetry_class;
    constexpr double pi = std::numbers::pi;
    if constexpr (D == 3) {
        auto R = [](double a, int axis) {
            return mat<3, double>(Eigen::AngleAxisd(a, vec<3, double>::Unit(axis)));
        };
        // A rotation by 1 rad generates a dense subgroup of the rotations about its axis.
        static const std::vector<symmetry_class_info<3>> classes{
            {C::isotropic, 2, {R(1, 2), R(1, 0)}},
            {C::cubic, 3, {R(pi / 2, 2), R(pi / 2, 0)}},
            {C::hexagonal, 5, {R(pi / 3, 2)}},
            {C::tetragonal, 6, {R(pi / 2, 2), R(pi, 0)}},
            {C::trigonal, 6, {R(2 * pi / 3, 2), R(pi, 0)}},
            {C::orthorhombic, 9, {R(pi, 0), R(pi, 1)}},
            {C::monoclinic, 13, {R(pi, 2)}},
            {C::triclinic, 21, {}},
        };
        return classes;
    } else {
        const mat<2, double> mirror = vec<2, double>(-1, 1).asDiagonal();
        static const std::vector<symmetry_class_info<2>> classes{
            {C::isotropic, 2, {rotation_2d(1.0)}},
            {C::square, 3, {rotation_2d(pi / 2), mirror}},
            {C::rectangular, 4, {mirror}},
            {C::oblique, 6, {}},
        };
        return classes;
    }
}

/// The information of class c in dimension D; throws std::invalid_argument for a class of the
/// other dimension.
template <int D>
const symmetry_class_info<D>& symmetry_class_of(symmetry_class c) {
    for (const auto& k : symmetry_classes<D>())
        if (k.id == c)
            return k;
    throw std::invalid_argument(std::string("the symmetry class ") + std::string(to_string(c)) +
                                " does not exist in " + std::to_string(D) + "D");
}

/// The matrix T_Q by which a rotation (or mirror) Q acts on Kelvin vectors.
template <int D>
Eigen::Matrix<double, independent_constants<D>, independent_constants<D>>
kelvin_vector_action(const mat<D, double>& Q) {
    constexpr int n = independent_constants<D>;
    const voigt_matrix<D, double> R = kelvin_rotation<D, double>(Q);
    Eigen::Matrix<double, n, n> T;
    for (int k = 0; k < n; ++k) {
        const voigt_matrix<D, double> K =
            vector_to_kelvin<D, double>(kelvin_vector<D, double>::Unit(k));
        T.col(k) = kelvin_to_vector<D, double>(voigt_matrix<D, double>(R * K * R.transpose()));
    }
    return T;
}

/// The projector onto the tensors of one class in canonical axes, in Kelvin vectors.
template <int D>
struct class_projector {
    static constexpr int n = independent_constants<D>;
    /// 1 - P: the residual map, whose norm is the distance to the class.
    Eigen::Matrix<double, n, n> residual;
    /// An orthonormal basis U of the class (P = U U^T): |c|^2 - |U^T c|^2 is the squared
    /// distance at a cost of n x constants flops, for screening (the residual, free of the
    /// cancellation, gives the result).
    Eigen::Matrix<double, Eigen::Dynamic, n> basis_t; ///< U^T
};

/// The projector of the class at index k of symmetry_classes<D>(), built once per class
/// (thread-safe static): the null space of sum_g (T_g - 1)^T (T_g - 1).
template <int D>
const class_projector<D>& projector(std::size_t k) {
    constexpr int n = independent_constants<D>;
    using matrix = Eigen::Matrix<double, n, n>;
    static const std::vector<class_projector<D>> projectors = [] {
        std::vector<class_projector<D>> out;
        for (const auto& c : symmetry_classes<D>()) {
            matrix A = matrix::Zero();
            for (const auto& g : c.generators) {
                const matrix d = kelvin_vector_action<D>(g) - matrix::Identity();
                A += d.transpose() * d;
            }
            const Eigen::SelfAdjointEigenSolver<matrix> eig(A);
            std::vector<int> null;
            for (int i = 0; i < n; ++i)
                if (eig.eigenvalues()[i] < 1e-9)
                    null.push_back(i);
            if (int(null.size()) != c.constants)
                throw std::logic_error("symmetry_class: the invariant subspace of " +
                                       std::string(to_string(c.id)) + " has dimension " +
                                       std::to_string(null.size()));
            class_projector<D> p;
            p.basis_t.resize(Eigen::Index(null.size()), n);
            for (std::size_t r = 0; r < null.size(); ++r)
                p.basis_t.row(Eigen::Index(r)) = eig.eigenvectors().col(null[r]).transpose();
            p.residual = matrix::Identity() - p.basis_t.transpose() * p.basis_t;
            out.push_back(std::move(p));
        }
        return out;
    }();
    return projectors[k];
}

/// The closest tensor of one class.
template <int D>
struct closest_tensor {
    symmetry_class id;
    double distance;                ///< |C - tensor| / |C| (Frobenius norm of C_ijkl)
    mat<D, double> axes;            ///< columns: the class's canonical axes in the lab frame
    voigt_matrix<D, double> tensor; ///< the closest tensor of the class, in the lab frame
    int evaluations = 0;            ///< objective evaluations spent on the search
};

namespace detail {

/// The rotations every screening tries (3D: 1000 Haar-random ones, fixed; 2D: 180 angles in
/// [0, pi)), with
/// their Kelvin matrices, computed once.
template <int D>
struct screening_set {
    std::vector<mat<D, double>> Q;
    std::vector<voigt_matrix<D, double>> R; ///< kelvin_rotation(Q^T)
    static const screening_set& get() {
        static const screening_set s = [] {
            screening_set t;
            if constexpr (D == 3) {
                t.Q = rotation_samples<3>(1000);
            } else { // a rotation by pi leaves a 2D tensor as it is: angles in [0, pi)
                for (int k = 0; k < 180; ++k)
                    t.Q.push_back(rotation_2d(std::numbers::pi * k / 180));
            }
            for (const auto& q : t.Q)
                t.R.push_back(kelvin_rotation<D, double>(mat<D, double>(q.transpose())));
            return t;
        }();
        return s;
    }
};

/// The tensor-dependent candidate axes: the identity and, in 3D, the eigenframes of C_ijkk and
/// C_ikjk with their axes permuted cyclically.
template <int D>
std::vector<mat<D, double>> axis_candidates(const voigt_matrix<D, double>& C) {
    std::vector<mat<D, double>> out{mat<D, double>::Identity()};
    if constexpr (D == 3) {
        mat<3, double> d = mat<3, double>::Zero(), v = mat<3, double>::Zero();
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k) {
                    d(i, j) += C(voigt<3>.index[i][j], voigt<3>.index[k][k]);
                    v(i, j) += C(voigt<3>.index[i][k], voigt<3>.index[j][k]);
                }
        for (const mat<3, double>& t : {d, v}) {
            mat<3, double> E = Eigen::SelfAdjointEigenSolver<mat<3, double>>(t).eigenvectors();
            if (E.determinant() < 0)
                E.col(2) *= -1;
            for (int s = 0; s < 3; ++s) {
                mat<3, double> P;
                for (int c = 0; c < 3; ++c)
                    P.col(c) = E.col((c + s) % 3);
                out.push_back(P);
            }
        }
    } else {
        (void)C;
    }
    return out;
}

/// Newton searches per class, from the best distinct candidates.
inline constexpr int searches_per_class = 20;

/// Rotations T that take the canonical axes of one class to a setting of another class that
/// holds it: the identity, the cyclic permutations of the axes (a trigonal or orthorhombic 2-fold
/// axis x or y becomes the monoclinic axis z) and the cube's body diagonal as z (cubic in
/// trigonal). 2D: the identity.
template <int D>
const std::vector<mat<D, double>>& class_transfers() {
    static const std::vector<mat<D, double>> transfers = [] {
        std::vector<mat<D, double>> t{mat<D, double>::Identity()};
        if constexpr (D == 3) {
            mat<3, double> P;
            P << 0, 0, 1, 1, 0, 0, 0, 1, 0; // columns e_2, e_3, e_1
            t.push_back(P);
            t.push_back(P * P);
            mat<3, double> B;
            B.col(0) = vec<3, double>(1, -1, 0).normalized();
            B.col(1) = vec<3, double>(1, 1, -2).normalized();
            B.col(2) = vec<3, double>(1, 1, 1).normalized();
            t.push_back(B);
        }
        return t;
    }();
    return transfers;
}

/// The generators L_i of the rotations about the body axes in the Kelvin representation,
/// d/dt kelvin_rotation(exp(t [e_i])) at t = 0. kelvin_rotation is quadratic in Q, so its
/// central difference at 1 +- [e_i] is exact.
template <int D>
const std::array<voigt_matrix<D, double>, rotation_parameters<D>>& kelvin_generators() {
    static const auto generators = [] {
        std::array<voigt_matrix<D, double>, rotation_parameters<D>> L;
        for (int i = 0; i < rotation_parameters<D>; ++i) {
            mat<D, double> A = mat<D, double>::Zero(); // d/dt rotation_exp(t e_i) at 0
            if constexpr (D == 2) {
                A << 0, -1, 1, 0;
            } else {
                const int j = (i + 1) % 3, k = (i + 2) % 3;
                A(k, j) = 1;
                A(j, k) = -1;
            }
            const mat<D, double> I = mat<D, double>::Identity();
            L[std::size_t(i)] = (kelvin_rotation<D, double>(mat<D, double>(I + A)) -
                                 kelvin_rotation<D, double>(mat<D, double>(I - A))) /
                                2;
        }
        return L;
    }();
    return generators;
}

/// The Kelvin matrix of C (Kelvin matrix K) seen in axes Q: Q^T . C.
template <int D>
voigt_matrix<D, double> seen_in_axes(const voigt_matrix<D, double>& K, const mat<D, double>& Q) {
    const voigt_matrix<D, double> R = kelvin_rotation<D, double>(mat<D, double>(Q.transpose()));
    return R * K * R.transpose();
}

/// Its Kelvin vector.
template <int D>
kelvin_vector<D, double> in_axes(const voigt_matrix<D, double>& K, const mat<D, double>& Q) {
    return kelvin_to_vector<D, double>(seen_in_axes<D>(K, Q));
}

/// The Kelvin matrix, in the lab frame, of the projection onto the class with axes Q of the
/// tensor whose Kelvin vector in those axes is c: Q . P(c), P = 1 - residual.
template <int D>
voigt_matrix<D, double> lab_projection(
    const kelvin_vector<D, double>& c,
    const Eigen::Matrix<double, independent_constants<D>, independent_constants<D>>& residual,
    const mat<D, double>& Q) {
    const voigt_matrix<D, double> R = kelvin_rotation<D, double>(Q);
    return R * vector_to_kelvin<D, double>(kelvin_vector<D, double>(c - residual * c)) *
           R.transpose();
}

/// The squared distance f(Q) = |(1 - P) (Q^T . C)|^2 of one class, with its exact gradient
/// and Hessian in the rotation parameters w of Q exp([w]). With K the Kelvin matrix seen in
/// axes Q, R = the residual (1 - P) K as a matrix and L_i the generators, K(w) = X K X^T with
/// X = exp(-w.L), so
///   dK/dw_i = K L_i - L_i K,
///   d2K/dw_i dw_j = S_ij K + K S_ij - L_i K L_j - L_j K L_i,   S_ij = (L_i L_j + L_j L_i) / 2,
///   g_i = 2 <R, dK/dw_i>,   H_ij = 2 <(1-P) dK_i, (1-P) dK_j> + 4 tr(K R S_ij) - 4 tr(R L_i K L_j)
/// (<,> the Frobenius product; R symmetric, L_i antisymmetric). 4 x 10^3 flops in 3D, against
/// 19 evaluations for central differences; a test checks them against those.
template <int D>
struct class_objective {
    static constexpr int n = independent_constants<D>;
    static constexpr int P = rotation_parameters<D>;
    const voigt_matrix<D, double>& K;            ///< Kelvin matrix of C, lab frame
    const Eigen::Matrix<double, n, n>& residual; ///< 1 - P of the class

    double operator()(const mat<D, double>& Q) const {
        return (residual * in_axes<D>(K, Q)).squaredNorm();
    }
    rotation_derivatives<P> derivatives(const mat<D, double>& Q) const {
        const auto& L = kelvin_generators<D>();
        const voigt_matrix<D, double> Kq = seen_in_axes<D>(K, Q);
        const voigt_matrix<D, double> Rm = vector_to_kelvin<D, double>(
            kelvin_vector<D, double>(residual * kelvin_to_vector<D, double>(Kq)));
        std::array<voigt_matrix<D, double>, P> KL, RL;
        std::array<kelvin_vector<D, double>, P> J;
        rotation_derivatives<P> d;
        for (int i = 0; i < P; ++i) {
            KL[std::size_t(i)] = Kq * L[std::size_t(i)];
            RL[std::size_t(i)] = Rm * L[std::size_t(i)];
            const voigt_matrix<D, double> dK = KL[std::size_t(i)] + KL[std::size_t(i)].transpose();
            d.g[i] = 2 * Rm.cwiseProduct(dK).sum();
            J[std::size_t(i)] = residual * kelvin_to_vector<D, double>(dK);
        }
        const voigt_matrix<D, double> KR = Kq * Rm;
        for (int i = 0; i < P; ++i)
            for (int j = 0; j <= i; ++j) {
                const voigt_matrix<D, double> S = (L[std::size_t(i)] * L[std::size_t(j)] +
                                                   L[std::size_t(j)] * L[std::size_t(i)]) /
                                                  2;
                const double second =
                    4 * KR.transpose().cwiseProduct(S).sum() -
                    4 * RL[std::size_t(i)].cwiseProduct(KL[std::size_t(j)].transpose()).sum();
                d.H(i, j) = d.H(j, i) = 2 * J[std::size_t(i)].dot(J[std::size_t(j)]) + second;
            }
        return d;
    }
};

} // namespace detail

/// The closest tensor of every class of dimension D (in symmetry_classes<D>() order). Throws
/// std::invalid_argument for a non-finite or zero C.
template <int D>
std::vector<closest_tensor<D>> closest_symmetric_tensors(const voigt_matrix<D, double>& C_in) {
    constexpr int n = independent_constants<D>;
    const voigt_matrix<D, double> C = (C_in + C_in.transpose()) / 2;
    if (!C.allFinite())
        throw std::invalid_argument("the elastic tensor has a non-finite entry");
    const voigt_matrix<D, double> K = to_kelvin<D, double>(C);
    const double norm = K.norm();
    if (!(norm > 0))
        throw std::invalid_argument("the elastic tensor is zero: it is in every symmetry class");
    const auto& classes = symmetry_classes<D>();
    const auto& screen = detail::screening_set<D>::get();
    const std::vector<mat<D, double>> own = detail::axis_candidates<D>(C);
    // C seen in every screened axes, once for all classes.
    std::vector<kelvin_vector<D, double>> seen;
    seen.reserve(screen.Q.size());
    for (const auto& R : screen.R)
        seen.push_back(kelvin_to_vector<D, double>(voigt_matrix<D, double>(R * K * R.transpose())));
    const double norm2 = norm * norm;
    std::vector<closest_tensor<D>> out;
    // The isotropic class comes first: its distance, the size of C's anisotropic part, scales
    // the distinctness of the candidates of the others.
    if (classes.front().id != symmetry_class::isotropic)
        throw std::logic_error("closest_symmetric_tensors: the isotropic class must come first");
    for (std::size_t k = 0; k < classes.size(); ++k) {
        const class_projector<D>& proj = projector<D>(k);
        const Eigen::Matrix<double, n, n>& res = proj.residual;
        const detail::class_objective<D> f{K, res};
        auto exact = [&](const mat<D, double>& Q, double, int& evaluations) {
            evaluations += 3; // about what the derivatives cost
            return f.derivatives(Q);
        };
        rotation_minimum<D> best{mat<D, double>::Identity(), f(mat<D, double>::Identity()), 1};
        const bool search = classes[k].id != symmetry_class::isotropic &&
                            classes[k].constants < n; // the others do not depend on the axes
        if (search) {
            // The screened candidates, the tensor's own, and the axes found for the classes
            // before this one taken into this class's setting: a class that holds an earlier
            // one is then never further than it.
            std::vector<std::pair<double, mat<D, double>>> candidates;
            for (std::size_t s = 0; s < screen.Q.size(); ++s)
                candidates.push_back({norm2 - (proj.basis_t * seen[s]).squaredNorm(), screen.Q[s]});
            int evaluations = int(screen.Q.size());
            for (const auto& Q : own)
                candidates.push_back({f(Q), Q});
            for (const auto& earlier : out)
                for (const auto& T : detail::class_transfers<D>()) {
                    const mat<D, double> Q = earlier.axes * T;
                    candidates.push_back({f(Q), Q});
                }
            evaluations += int(candidates.size() - screen.Q.size());
            std::sort(candidates.begin(), candidates.end(),
                      [](const auto& a, const auto& b) { return a.first < b.first; });
            best.value = std::numeric_limits<double>::infinity();
            // Candidates are told apart by their closest tensors in the lab frame, which axes
            // related by the class's own symmetries share: a new search only where a candidate
            // projects further from every one already searched than half its own distance to
            // the class (two minima as near as that are one basin; a nearly square tensor has
            // rectangular minima at its square axes and 45 degrees off, a distance apart).
            std::vector<voigt_matrix<D, double>> chosen;
            for (const auto& [v, Q] : candidates) {
                if (int(chosen.size()) == detail::searches_per_class)
                    break;
                const double apart =
                    std::max(0.5 * std::sqrt(std::max(v, 0.0)), 1e-3 * out.front().distance * norm);
                const voigt_matrix<D, double> T =
                    detail::lab_projection<D>(detail::in_axes<D>(K, Q), res, Q);
                bool distinct = true;
                for (const auto& c : chosen)
                    distinct = distinct && (c - T).norm() > apart;
                if (!distinct)
                    continue;
                chosen.push_back(T);
                const rotation_minimum<D> m =
                    minimise_rotation_with<D, rotation_parameters<D>>(f, exact, Q);
                evaluations += m.evaluations;
                if (m.value < best.value)
                    best = m;
            }
            best.evaluations = evaluations;
        }
        const kelvin_vector<D, double> c = detail::in_axes<D>(K, best.Q);
        const kelvin_vector<D, double> r = res * c;
        closest_tensor<D> t;
        t.id = classes[k].id;
        t.distance = r.norm() / norm;
        t.axes = best.Q;
        t.tensor = from_kelvin<D, double>(detail::lab_projection<D>(c, res, best.Q));
        t.evaluations = best.evaluations;
        out.push_back(t);
    }
    return out;
}

/// The most symmetric class whose distance is at most `tolerance` (ties in the number of
/// constants go to the nearer class).
template <int D>
symmetry_class most_symmetric_class(const std::vector<closest_tensor<D>>& closest,
                                    double tolerance) {
    const auto& classes = symmetry_classes<D>();
    int best = -1;
    for (std::size_t k = 0; k < closest.size(); ++k) {
        if (!(closest[k].distance <= tolerance))
            continue;
        if (best < 0 || classes[k].constants < classes[std::size_t(best)].constants ||
            (classes[k].constants == classes[std::size_t(best)].constants &&
             closest[k].distance < closest[std::size_t(best)].distance))
            best = int(k);
    }
    return best < 0 ? classes.back().id : classes[std::size_t(best)].id;
}

} // namespace granvox
