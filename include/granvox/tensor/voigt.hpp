/// @file voigt.hpp  Voigt algebra generated for D = 2 and 3: index maps, strain/stress
/// conversions, elementary strains (paper Appendix B), rotations and compliance.
///
/// Conventions (docs/PHYSICS.md section 3):
/// - Voigt order: the D normal components first, then the off-diagonal pairs (i < j) in reverse
///   lexicographic order. 3D: xx, yy, zz, yz, xz, xy. 2D: xx, yy, xy.
/// - Strains use engineering shear components (e_voigt = 2 e_ij off the diagonal), stresses the
///   tensor components, so that sigma_m = C_mn e_n and C_mn = C_ijkl with no factors.
/// - Rotations act on tensors as a' = Q a Q^T.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Dense>

#include "granvox/core/dimension.hpp"

namespace granvox {

/// Number of Voigt components D(D+1)/2: 3 in 2D, 6 in 3D.
template <int D>
requires spatial_dimension<D>
inline constexpr int voigt_size = D * (D + 1) / 2;

/// Number of independent elastic constants of a triclinic solid, D(D+1)(D^2+D+2)/8: 6 and 21.
template <int D>
requires spatial_dimension<D>
inline constexpr int independent_constants = D * (D + 1) * (D * D + D + 2) / 8;

/// A Voigt vector (strain with engineering shears, or stress).
template <int D, real_scalar T = double>
using voigt_vector = Eigen::Matrix<T, voigt_size<D>, 1>;

/// A Voigt matrix, e.g. the elastic modulus tensor C_mn or the compliance S_mn.
template <int D, real_scalar T = double>
using voigt_matrix = Eigen::Matrix<T, voigt_size<D>, voigt_size<D>>;

/// The generated Voigt index tables of dimension D.
/// Invariant: pair[index[i][j]] == {min(i,j), max(i,j)} and index[pair[m]] == m.
template <int D>
requires spatial_dimension<D>
struct voigt_table {
    std::array<std::array<int, 2>, voigt_size<D>> pair{}; ///< Voigt index -> (i, j), i <= j
    std::array<std::array<int, D>, D> index{};            ///< (i, j) -> Voigt index

    /// Generates the tables from D alone: diagonal first, then off-diagonal pairs in reverse
    /// lexicographic order (3D: (1,2), (0,2), (0,1); 2D: (0,1)).
    constexpr voigt_table() {
        int m = 0;
        for (int i = 0; i < D; ++i)
            pair[m++] = {i, i};
        for (int i = D - 1; i >= 0; --i)
            for (int j = D - 1; j > i; --j)
                pair[m++] = {i, j};
        for (int n = 0; n < voigt_size<D>; ++n) {
            index[pair[n][0]][pair[n][1]] = n;
            index[pair[n][1]][pair[n][0]] = n;
        }
    }
};

/// The Voigt tables of dimension D, evaluated at compile time.
template <int D>
inline constexpr voigt_table<D> voigt{};

/// The name of Voigt component m from its index pair: "xx", "yy", "zz", "yz", "xz", "xy".
template <int D>
std::string voigt_label(int m) {
    constexpr char axis[] = "xyz";
    return {axis[voigt<D>.pair[std::size_t(m)][0]], axis[voigt<D>.pair[std::size_t(m)][1]]};
}

/// True for the shear (off-diagonal) Voigt components m >= D.
template <int D>
constexpr bool is_shear(int m) {
    return m >= D;
}

/// Number of tensor index pairs (i, j) that map to Voigt index m: 1 for normal, 2 for shear.
template <int D>
constexpr int multiplicity(int m) {
    return is_shear<D>(m) ? 2 : 1;
}

/// Symmetric strain tensor -> Voigt vector with engineering shears (e_m = 2 e_ij for i != j).
template <int D, class T>
voigt_vector<D, T> strain_to_voigt(const mat<D, T>& e) {
    voigt_vector<D, T> v;
    for (int m = 0; m < voigt_size<D>; ++m) {
        const auto [i, j] = voigt<D>.pair[m];
        v[m] = is_shear<D>(m) ? e(i, j) + e(j, i) : e(i, i);
    }
    return v;
}

/// Voigt vector with engineering shears -> symmetric strain tensor.
template <int D, class T>
mat<D, T> voigt_to_strain(const voigt_vector<D, T>& v) {
    mat<D, T> e;
    for (int i = 0; i < D; ++i)
        for (int j = 0; j < D; ++j)
            e(i, j) = i == j ? v[i] : v[voigt<D>.index[i][j]] / T(2);
    return e;
}

/// Stress tensor -> Voigt vector (tensor components; the symmetric part is taken).
template <int D, class T>
voigt_vector<D, T> stress_to_voigt(const mat<D, T>& s) {
    voigt_vector<D, T> v;
    for (int m = 0; m < voigt_size<D>; ++m) {
        const auto [i, j] = voigt<D>.pair[m];
        v[m] = (s(i, j) + s(j, i)) / T(2);
    }
    return v;
}

/// Voigt stress vector -> symmetric stress tensor.
template <int D, class T>
mat<D, T> voigt_to_stress(const voigt_vector<D, T>& v) {
    mat<D, T> s;
    for (int i = 0; i < D; ++i)
        for (int j = 0; j < D; ++j)
            s(i, j) = v[voigt<D>.index[i][j]];
    return s;
}

/// The component C_ijkl of the fourth-order tensor whose Voigt matrix is C (C_ijkl = C_mn).
template <int D, class T>
T tensor_component(const voigt_matrix<D, T>& C, int i, int j, int k, int l) {
    return C(voigt<D>.index[i][j], voigt<D>.index[k][l]);
}

/// |C - reference| / |reference| (Frobenius norms): how far a tensor is from a reference, the one
/// measure the library, the CLI and the examples compare elastic tensors by.
template <class A, class B>
auto relative_difference(const Eigen::MatrixBase<A>& c, const Eigen::MatrixBase<B>& reference) {
    return (c - reference).norm() / reference.norm();
}

/// Elementary strain matrix Gamma_m of the paper's Appendix B, for a strain step gamma.
/// m < D: uniaxial compression, -gamma at (m, m). m >= D: simple shear, +gamma at (i, j) with
/// (i, j) = voigt<D>.pair[m], i < j (3D: Gamma_4 yz, Gamma_5 xz, Gamma_6 xy). Positions deform
/// as row vectors r -> r (Gamma + I), i.e. as column vectors r -> (I + Gamma^T) r.
template <int D, class T = double>
mat<D, T> elementary_strain(int m, T gamma) {
    mat<D, T> g = mat<D, T>::Zero();
    const auto [i, j] = voigt<D>.pair[m];
    g(i, j) = is_shear<D>(m) ? gamma : -gamma;
    return g;
}

/// Sign s_m of the Voigt strain of Gamma_m per unit gamma: strain_to_voigt(sym Gamma_m) =
/// s_m gamma e_m, with s_m = -1 for the compressive and +1 for the shear strains.
template <int D>
constexpr int elementary_strain_sign(int m) {
    return is_shear<D>(m) ? 1 : -1;
}

/// Stress-type Bond matrix M(Q): stress_to_voigt(Q s Q^T) = M stress_to_voigt(s) for symmetric s.
/// Rotated moduli follow as C' = M C M^T (C'_ijkl = Q_ip Q_jq Q_kr Q_ls C_pqrs).
template <int D, class T>
voigt_matrix<D, T> bond_matrix(const mat<D, T>& Q) {
    voigt_matrix<D, T> M;
    for (int m = 0; m < voigt_size<D>; ++m) {
        const auto [i, j] = voigt<D>.pair[m];
        for (int n = 0; n < voigt_size<D>; ++n) {
            const auto [k, l] = voigt<D>.pair[n];
            M(m, n) = is_shear<D>(n) ? Q(i, k) * Q(j, l) + Q(i, l) * Q(j, k) : Q(i, k) * Q(j, l);
        }
    }
    return M;
}

/// Moduli in the frame rotated by Q: C'_ijkl = Q_ip Q_jq Q_kr Q_ls C_pqrs.
template <int D, class T>
voigt_matrix<D, T> rotate(const voigt_matrix<D, T>& C, const mat<D, T>& Q) {
    const voigt_matrix<D, T> M = bond_matrix<D, T>(Q);
    return M * C * M.transpose();
}

/// 2D rotation by angle theta (counter-clockwise).
template <class T>
mat<2, T> rotation_2d(T theta) {
    using std::cos, std::sin;
    mat<2, T> Q;
    Q << cos(theta), -sin(theta), sin(theta), cos(theta);
    return Q;
}

/// 3D rotation from ZXZ Euler angles: Q = R_z(theta) R_x(phi) R_z(psi) (paper Sec. II C).
template <class T>
mat<3, T> rotation_zxz(T theta, T phi, T psi) {
    using std::cos, std::sin;
    auto rz = [](T a) {
        mat<3, T> r;
        r << cos(a), -sin(a), T(0), sin(a), cos(a), T(0), T(0), T(0), T(1);
        return r;
    };
    mat<3, T> rx;
    rx << T(1), T(0), T(0), T(0), cos(phi), -sin(phi), T(0), sin(phi), cos(phi);
    return rz(theta) * rx * rz(psi);
}

/// Compliance S = C^-1 (Voigt, engineering strains: e = S sigma). Returns false, and leaves S
/// untouched, when C is singular to working precision (full-pivoting LU rank test).
template <int D, class T>
bool compliance(const voigt_matrix<D, T>& C, voigt_matrix<D, T>& S) {
    const Eigen::FullPivLU<voigt_matrix<D, T>> lu(C);
    if (!lu.isInvertible())
        return false;
    S = lu.inverse();
    return true;
}

} // namespace granvox
