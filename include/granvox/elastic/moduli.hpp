/// @file moduli.hpp  The elastic modulus tensor of a scene from its strain derivatives: the
/// paper's strain directions, the energy and the stress-slope definitions, and their spectra.
///
/// Strains. The paper's elementary strain Gamma_m (Appendix B, tensor/voigt.hpp) moves every
/// point as r -> (I + Gamma_m^T) r. Per unit Voigt strain e_m (engineering shears) that is the
/// deformation gradient F = I + e_m E_m with E_m = s_m Gamma_m(1)^T: E_m = e_a e_a^T for the
/// normal components (a, a) and E_m = e_j e_i^T for the shear (i, j), i < j (3D yz: F_zy).
///
/// Let W(F) = min over the free degrees of freedom of U (the relaxed energy), G1 = dW/dF = dU/dF
/// and G2 = d2W/dF dF = d2U/dF dF - Xi^T H^+ Xi, all at F = I. Then
/// - energy definition:  C^E_mn = (1/V) E_m : G2 : E_n, so that
///   W(e) - W(0) = V (s : e + 1/2 C^E_mn e_m e_n) with the pre-stress s = G1 / V (symmetric);
/// - stress definition:  C^S_mn = d sigma_n / d e_m, sigma = -Sigma the Cauchy stress (tension
///   positive) of the deformed scene, Sigma the virial (compression positive). With (a, b) the
///   components of n, d sigma_ab / dF_cd = (1/V) (G2_abcd + delta_bc G1_ad - delta_cd G1_ab).
///   The paper's C_mn = dSigma_n/dgamma_m is C^S_mn with the sign s_m of the strain direction:
///   dSigma_n / dgamma_m = -s_m C^S_mn, positive for compression rows, negative for shears.
/// Both are stored as C(m, n), row = strain, column = stress. C^E is symmetric; C^S differs from
/// it by terms linear in the pre-stress (stress_minus_energy()) and need not be symmetric.
/// Quadratic forms (R_Gamma, the anisotropy measures) only see the symmetric part.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/enum_names.hpp"
#include "granvox/tensor/voigt.hpp"

namespace granvox::elastic {

/// Which modulus tensor: the Hessian of the relaxed energy or the slope of the stress.
enum class definition { energy, stress };

inline constexpr enum_names<definition, 2> definition_names{
    "modulus definition", {{{definition::energy, "energy"}, {definition::stress, "stress"}}}};

inline std::string_view to_string(definition d) {
    return definition_names.name(d);
}

/// Parses "energy" or "stress"; throws std::invalid_argument otherwise.
inline definition parse_definition(std::string_view s) {
    return definition_names.parse(s);
}

/// d2U/dF dF, index a D + b for F_ab.
template <int D, class T>
using strain_matrix = Eigen::Matrix<T, D * D, D * D>;

/// The deformation-gradient direction E_m of a unit Voigt strain e_m (see the file comment).
template <int D, class T>
mat<D, T> strain_direction(int m) {
    return mat<D, T>(T(elementary_strain_sign<D>(m)) *
                     elementary_strain<D, T>(m, T(1)).transpose());
}

/// The F-space vector (index a D + b) of E_m.
template <int D, class T>
Eigen::Matrix<T, D * D, 1> strain_direction_vector(int m) {
    const mat<D, T> e = strain_direction<D, T>(m);
    Eigen::Matrix<T, D * D, 1> v;
    for (int a = 0; a < D; ++a)
        for (int b = 0; b < D; ++b)
            v[a * D + b] = e(a, b);
    return v;
}

/// C^E_mn = (1/V) E_m : G2 : E_n.
template <int D, class T>
voigt_matrix<D, T> energy_moduli(const strain_matrix<D, T>& g2, T volume) {
    voigt_matrix<D, T> c;
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = 0; n < voigt_size<D>; ++n)
            c(m, n) = strain_direction_vector<D, T>(m).dot(g2 * strain_direction_vector<D, T>(n)) /
                      volume;
    return c;
}

/// C^S_mn = (1/V) E_m,cd (G2_abcd + delta_bc G1_ad - v_cd G1_ab), (a, b) = voigt pair of n,
/// with v_cd = (dV/dF_cd) / V the relative change of volume: delta_cd when the volume follows F
/// affinely (a periodic cell, held walls), plus `volume_relaxation`_cd when free wall vertices
/// relax (their share of dV/dF / V).
template <int D, class T>
voigt_matrix<D, T> stress_moduli(const strain_matrix<D, T>& g2, const mat<D, T>& g1, T volume,
                                 const mat<D, T>* volume_relaxation = nullptr) {
    voigt_matrix<D, T> c;
    for (int m = 0; m < voigt_size<D>; ++m) {
        const mat<D, T> e = strain_direction<D, T>(m);
        for (int n = 0; n < voigt_size<D>; ++n) {
            const auto [a, b] = voigt<D>.pair[n];
            T v = 0;
            for (int cc = 0; cc < D; ++cc)
                for (int d = 0; d < D; ++d) {
                    if (e(cc, d) == T(0))
                        continue;
                    T k = g2(a * D + b, cc * D + d);
                    if (b == cc)
                        k += g1(a, d);
                    if (cc == d)
                        k -= g1(a, b);
                    if (volume_relaxation)
                        k -= (*volume_relaxation)(cc, d) * g1(a, b);
                    v += e(cc, d) * k;
                }
            c(m, n) = v / volume;
        }
    }
    return c;
}

/// C^S - C^E from the stress alone (Sigma the virial, compression positive): what separates the
/// two definitions, derived from G2_abcd - G2_bacd = delta_ac G1_bd - delta_bc G1_ad for central
/// pair forces and G1 = -V Sigma. Used to test the two definitions against each other.
template <int D, class T>
voigt_matrix<D, T> stress_minus_energy(const mat<D, T>& virial) {
    const mat<D, T> g1 = -virial; // G1 / V
    voigt_matrix<D, T> c;
    for (int m = 0; m < voigt_size<D>; ++m) {
        const mat<D, T> e = strain_direction<D, T>(m);
        for (int n = 0; n < voigt_size<D>; ++n) {
            const auto [a, b] = voigt<D>.pair[n];
            const mat<D, T> en = strain_direction<D, T>(n);
            // E_n is (a, b) or its transpose (b, a): the G2 rows differ by the identity above.
            const bool transposed = en(a, b) == T(0);
            T v = 0;
            for (int cc = 0; cc < D; ++cc)
                for (int d = 0; d < D; ++d) {
                    if (e(cc, d) == T(0))
                        continue;
                    T k = 0;
                    if (transposed) // G2_abcd - G2_bacd
                        k += (a == cc ? g1(b, d) : T(0)) - (b == cc ? g1(a, d) : T(0));
                    if (b == cc)
                        k += g1(a, d);
                    if (cc == d)
                        k -= g1(a, b);
                    v += e(cc, d) * k;
                }
            c(m, n) = v;
        }
    }
    return c;
}

/// Eigenvalues of the symmetric part of C, ascending.
template <int D, class T>
voigt_vector<D, T> moduli_eigenvalues(const voigt_matrix<D, T>& c) {
    const voigt_matrix<D, T> s = (c + c.transpose()) / T(2);
    Eigen::SelfAdjointEigenSolver<voigt_matrix<D, T>> es(s, Eigen::EigenvaluesOnly);
    return es.eigenvalues();
}

/// |C - C^T|_F / |C|_F: how far a stress-slope tensor is from symmetric.
template <int D, class T>
T asymmetry(const voigt_matrix<D, T>& c) {
    const T nrm = c.norm();
    return nrm > T(0) ? T((c - c.transpose()).norm() / nrm) : T(0);
}

} // namespace granvox::elastic
