/// @file crystal.test.cpp  Affine crystals: their modulus tensor has a closed form (no
/// non-affine relaxation in a Bravais lattice), which linear response, the finite-strain protocol
/// and the energy of strained lattices must reproduce; a compressed lattice separates the energy
/// and stress definitions by the pre-stress terms of stress_minus_energy().
#include <memory>

#include <doctest/doctest.h>

#include "granvox/elastic/finite_strain.hpp"
#include "granvox/elastic/linear_response.hpp"
#include "granvox/minimize/fire.hpp"
#include "granvox/scene/scene.hpp"
#include "support/configs.hpp"

using namespace granvox;

namespace {

/// A monodisperse Bravais lattice (2D triangular, 3D fcc) with nearest-neighbour distance d and
/// grain diameter 1, in a periodic cell of nc^D conventional cells; its bond vectors (one of each
/// +-pair) for the closed form.
template <int D, class T>
struct lattice {
    std::unique_ptr<periodic_scene<D, harmonic, T>> scene;
    Eigen::Matrix<T, Eigen::Dynamic, 1> x;
    std::vector<vec<D, T>> bonds; ///< half of the nearest-neighbour vectors
    T volume_per_grain = 0;

    lattice(T d, int nc) {
        std::vector<vec<D, T>> basis;
        mat<D, T> cell;
        if constexpr (D == 2) {
            const T h = std::sqrt(T(3)) / T(2) * d; // rectangular cell of 2 grains
            cell << d, 0, 0, T(2) * h;
            basis = {vec<D, T>(0, 0), vec<D, T>(d / T(2), h)};
            bonds = {vec<D, T>(d, 0), vec<D, T>(d / T(2), h), vec<D, T>(-d / T(2), h)};
        } else {
            const T a = std::sqrt(T(2)) * d;
            cell = a * mat<D, T>::Identity();
            basis = {vec<D, T>(0, 0, 0), vec<D, T>(0, a / 2, a / 2), vec<D, T>(a / 2, 0, a / 2),
                     vec<D, T>(a / 2, a / 2, 0)};
            const T b = a / 2;
            bonds = {vec<D, T>(b, b, 0),  vec<D, T>(b, -b, 0), vec<D, T>(b, 0, b),
                     vec<D, T>(b, 0, -b), vec<D, T>(0, b, b),  vec<D, T>(0, b, -b)};
        }
        const int per = int(basis.size());
        int cells = 1;
        for (int a = 0; a < D; ++a)
            cells *= nc;
        const int n = cells * per;
        x.resize(D * n);
        int k = 0;
        for (int c = 0; c < cells; ++c) {
            vec<D, T> o;
            int rest = c;
            for (int a = 0; a < D; ++a) {
                o[a] = T(rest % nc);
                rest /= nc;
            }
            for (const auto& b : basis)
                x.template segment<D>(D * k++) = cell * o + b;
        }
        volume_per_grain = cell.determinant() / T(per);
        scene = std::make_unique<periodic_scene<D, harmonic, T>>(
            periodic<D, T>(mat<D, T>(T(nc) * cell)),
            Eigen::Matrix<T, Eigen::Dynamic, 1>::Constant(n, T(0.5)));
    }

    /// Closed form: C^E_mn = (1/v) sum_bonds E_m : K r r : E_n with the harmonic bond
    /// K = k n n^T + (t/d)(I - n n^T), k = U'' = 1, t = U' = -(1 - d) (diameter 1, eps 1).
    voigt_matrix<D, T> closed_form_energy(T d) const {
        const T k = 1, t = -(T(1) - d);
        voigt_matrix<D, T> c = voigt_matrix<D, T>::Zero();
        for (const auto& r : bonds) {
            const vec<D, T> nv = r / r.norm();
            const mat<D, T> K =
                k * nv * nv.transpose() + (t / d) * (mat<D, T>::Identity() - nv * nv.transpose());
            for (int m = 0; m < voigt_size<D>; ++m)
                for (int q = 0; q < voigt_size<D>; ++q) {
                    const mat<D, T> Em = elastic::strain_direction<D, T>(m);
                    const mat<D, T> En = elastic::strain_direction<D, T>(q);
                    // E_m : G2 : E_n with G2_abcd = K_ac r_b r_d: (E_m r) . K (E_n r)
                    c(m, q) += (Em * r).dot(K * (En * r));
                }
        }
        return c / volume_per_grain;
    }
};

} // namespace

TEST_CASE_TEMPLATE("a compressed Bravais lattice: linear response equals the closed form", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    const T d = T(0.97);
    lattice<D, T> L(d, D == 2 ? 4 : 3);
    auto& s = *L.scene;
    Eigen::Matrix<T, Eigen::Dynamic, 1> g(s.dof());
    s.energy_gradient(L.x, g);
    REQUIRE(g.cwiseAbs().maxCoeff() < T(1e-13)); // a lattice is in equilibrium by symmetry
    const auto lr = elastic::linear_response(s, L.x);
    REQUIRE(lr.ok);
    CHECK(lr.rattlers == 0);
    // Bravais lattice: every grain is a centre of inversion, no non-affine relaxation.
    CHECK(lr.G2_relaxation.norm() <= T(1e-12) * lr.G2_affine.norm());
    const auto cf = L.closed_form_energy(d);
    CHECK((lr.C_energy - cf).norm() <= T(1e-12) * cf.norm());
    // Pressure and the pre-stress terms that separate the definitions.
    const auto diff = elastic::stress_minus_energy<D, T>(lr.stress);
    CHECK((lr.C_stress - lr.C_energy - diff).norm() <= T(1e-12) * cf.norm());
    CHECK(diff.norm() > T(1e-3) * cf.norm()); // the difference is not trivially zero here
    // A stable crystal: C^E positive definite.
    CHECK(elastic::moduli_eigenvalues<D, T>(lr.C_energy).minCoeff() > T(0));
    if constexpr (D == 2) {
        // Triangular lattice, bond stiffness k and tension t: C11 = (d^2/v)(9/8 (k - t/d) +
        // 3/2 t/d), C12 = (d^2/v) 3/8 (k - t/d), C33 = (d^2/v)(3/8 (k - t/d) + 3/2 t/d); the
        // pre-stress breaks C11 - C12 = 2 C33 by -(3/2) d t / v.
        const auto& c = lr.C_energy;
        const double v = std::sqrt(3.0) / 2 * double(d * d), k = 1, t = -(1 - double(d));
        const double dd = double(d), w = dd * dd / v;
        CHECK(double(c(0, 0)) ==
              doctest::Approx(w * (9.0 / 8 * (k - t / dd) + 1.5 * t / dd)).epsilon(1e-12));
        CHECK(double(c(0, 1)) == doctest::Approx(w * 3.0 / 8 * (k - t / dd)).epsilon(1e-12));
        CHECK(double(c(2, 2)) ==
              doctest::Approx(w * (3.0 / 8 * (k - t / dd) + 1.5 * t / dd)).epsilon(1e-12));
        CHECK(double(c(0, 0) - c(0, 1) - 2 * c(2, 2)) ==
              doctest::Approx(-1.5 * dd * t / v).epsilon(1e-10));
    }
}

TEST_CASE_TEMPLATE("the energy definition is the curvature of the strained lattice's energy", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    const double d = 0.97;
    lattice<D, double> L(d, D == 2 ? 4 : 3);
    auto& s = *L.scene;
    const auto lr = elastic::linear_response(s, L.x);
    REQUIRE(lr.ok);
    const double V = s.volume(), gamma = 1e-4;
    // W(e) = U(0) + V (s : e) + V/2 C^E e e + O(e^3), s = G1/V: check with e = +-gamma e_m
    // (second difference of U; a lattice needs no relaxation).
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = 0; n < voigt_size<D>; ++n) {
            auto energy = [&](double em, double en) {
                auto sc = s;
                Eigen::VectorXd y = L.x;
                sc.deform(y, mat<D, double>(mat<D, double>::Identity() +
                                            em * elastic::strain_direction<D, double>(m) +
                                            en * elastic::strain_direction<D, double>(n)));
                return sc.energy(y);
            };
            const double d2 = (energy(gamma, gamma) - energy(gamma, -gamma) -
                               energy(-gamma, gamma) + energy(-gamma, -gamma)) /
                              (4 * gamma * gamma * V);
            CAPTURE(m);
            CAPTURE(n);
            CHECK(d2 == doctest::Approx(lr.C_energy(m, n)).epsilon(1e-5).scale(lr.C_energy.norm()));
        }
}

TEST_CASE_TEMPLATE("finite strain on a lattice reproduces both definitions", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const double d = 0.97;
    lattice<D, double> L(d, D == 2 ? 4 : 3);
    auto& s = *L.scene;
    const auto lr = elastic::linear_response(s, L.x);
    REQUIRE(lr.ok);
    elastic::finite_strain_params<double> fp; // relaxation: prm.relax, FIRE 2.0 to 1e-14
    fp.gamma = 1e-6;
    fp.scheme = elastic::difference::central;
    const auto fs = elastic::finite_strain(s, L.x, fp);
    REQUIRE(fs.ok);
    CHECK((fs.C_stress - lr.C_stress).norm() <= 1e-7 * lr.C_stress.norm());
    CHECK((fs.C_energy - lr.C_energy).norm() <= 1e-7 * lr.C_energy.norm());
    // Paper sign convention: dSigma_n/dgamma_m = -s_m C^S_mn is positive on the compressive rows
    // and negative on the shear rows of the diagonal.
    for (int m = 0; m < voigt_size<D>; ++m) {
        const double dsigma_dgamma = -elementary_strain_sign<D>(m) * fs.C_stress(m, m);
        CHECK((is_shear<D>(m) ? -dsigma_dgamma : dsigma_dgamma) > 0);
    }
}
