/// @file kelvin.hpp  The Kelvin (Mandel) representation of an elastic tensor: the Voigt matrix
/// with its shear rows and columns scaled by sqrt(2), in which the Frobenius norm is the norm of
/// the fourth-order tensor and a rotation acts as an orthogonal matrix (docs/ANISOTROPY.md,
/// "Kelvin form").
///
///   K = W C W,  W = diag(1, ..., 1, sqrt 2, ..., sqrt 2)   (D ones, then the shears),
///   |K|_F^2 = C_ijkl C_ijkl,   rotate(C, Q) <-> R K R^T with R = W M(Q) W^-1 orthogonal,
/// and, stored as a vector of its upper triangle with the off-diagonal entries scaled by sqrt(2)
/// (kelvin_vector), |vector|_2 = |K|_F: the space of elastic tensors becomes plain R^n,
/// n = D(D+1)(D^2+D+2)/8, in which the tensors of a symmetry class form a linear subspace.
#pragma once

#include <cmath>

#include <Eigen/Dense>

#include "granvox/tensor/voigt.hpp"

namespace granvox {

/// The Kelvin vector of an elastic tensor: independent_constants<D> entries.
template <int D, class T = double>
using kelvin_vector = Eigen::Matrix<T, independent_constants<D>, 1>;

/// The Kelvin weight of Voigt component m: 1 for a normal, sqrt(2) for a shear component.
template <int D, class T>
T kelvin_weight(int m) {
    using std::sqrt;
    return is_shear<D>(m) ? sqrt(T(2)) : T(1);
}

/// Voigt matrix (engineering shear strains) -> Kelvin matrix W C W.
template <int D, class T>
voigt_matrix<D, T> to_kelvin(const voigt_matrix<D, T>& C) {
    voigt_matrix<D, T> K;
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = 0; n < voigt_size<D>; ++n)
            K(m, n) = kelvin_weight<D, T>(m) * kelvin_weight<D, T>(n) * C(m, n);
    return K;
}

/// Kelvin matrix -> Voigt matrix (the inverse of to_kelvin).
template <int D, class T>
voigt_matrix<D, T> from_kelvin(const voigt_matrix<D, T>& K) {
    voigt_matrix<D, T> C;
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = 0; n < voigt_size<D>; ++n)
            C(m, n) = K(m, n) / (kelvin_weight<D, T>(m) * kelvin_weight<D, T>(n));
    return C;
}

/// The norm of the fourth-order tensor whose Voigt matrix is C: sqrt(C_ijkl C_ijkl).
template <int D, class T>
T tensor_norm(const voigt_matrix<D, T>& C) {
    return to_kelvin<D, T>(C).norm();
}

/// The orthogonal matrix R(Q) = W M(Q) W^-1 by which a rotation acts on Kelvin matrices.
template <int D, class T>
voigt_matrix<D, T> kelvin_rotation(const mat<D, T>& Q) {
    voigt_matrix<D, T> R = bond_matrix<D, T>(Q);
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = 0; n < voigt_size<D>; ++n)
            R(m, n) *= kelvin_weight<D, T>(m) / kelvin_weight<D, T>(n);
    return R;
}

/// Symmetric Kelvin matrix -> its vector (upper triangle, row by row, off-diagonal entries
/// times sqrt(2)), so that the Euclidean norm of the vector is the Frobenius norm of K.
template <int D, class T>
kelvin_vector<D, T> kelvin_to_vector(const voigt_matrix<D, T>& K) {
    using std::sqrt;
    kelvin_vector<D, T> v;
    int k = 0;
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = m; n < voigt_size<D>; ++n)
            v[k++] = n == m ? K(m, m) : sqrt(T(2)) * (K(m, n) + K(n, m)) / T(2);
    return v;
}

/// Kelvin vector -> symmetric Kelvin matrix (the inverse of kelvin_to_vector on symmetric K).
template <int D, class T>
voigt_matrix<D, T> vector_to_kelvin(const kelvin_vector<D, T>& v) {
    using std::sqrt;
    voigt_matrix<D, T> K;
    int k = 0;
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = m; n < voigt_size<D>; ++n, ++k)
            K(m, n) = K(n, m) = n == m ? v[k] : v[k] / sqrt(T(2));
    return K;
}

} // namespace granvox
