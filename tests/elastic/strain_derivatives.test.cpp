/// @file strain_derivatives.test.cpp  The strain derivatives of the pair term against finite
/// differences: dU/dF from U, d2U/dF dF from dU/dF, Xi = d2U/dx dF from the gradient, for
/// harmonic and Hertzian contacts, in 2D and 3D, in ordinary and multi-image (N = 16) cells.
#include <doctest/doctest.h>

#include "granvox/elastic/moduli.hpp"
#include "granvox/packing/jamming.hpp"
#include "support/configs.hpp"

using namespace granvox;

namespace {

/// A random overlapping configuration (not relaxed) of n bidisperse grains at fraction phi in a
/// sheared cell, so that no symmetry hides an index error.
template <int D, class Potential>
struct random_scene {
    periodic_scene<D, Potential, double> s;
    Eigen::VectorXd x;
    random_scene(int n, double phi, std::uint64_t seed)
        : s(make_box(n, phi), bidisperse_radii<double>(n)),
          x(random_positions<D, double>(s.boundary(), n, seed)) {}
    static periodic<D, double> make_box(int n, double phi) {
        auto box = cube_for_fraction<D, double>(bidisperse_radii<double>(n), phi);
        mat<D, double> F = mat<D, double>::Identity();
        F(0, 1) = 0.23;
        F(D - 1, 0) = -0.11;
        box.deform(F);
        return box;
    }
};

template <int D>
mat<D, double> unit(int a, int b) {
    mat<D, double> e = mat<D, double>::Zero();
    e(a, b) = 1;
    return e;
}

/// dU/dF referred to the undeformed state, at the scene deformed by F: G1(F) F^-T.
template <class Scene>
mat<Scene::dim, double> reference_strain_gradient(Scene s, Eigen::VectorXd x,
                                                  const mat<Scene::dim, double>& F) {
    s.deform(x, F);
    return s.strain_gradient(x) * F.inverse().transpose();
}

template <int D, class Potential>
void check_derivatives(int n, double phi, std::uint64_t seed) {
    random_scene<D, Potential> rs(n, phi, seed);
    auto& s = rs.s;
    const Eigen::VectorXd& x = rs.x;
    REQUIRE(s.contacts(x).size() > std::size_t(n));
    const auto g1 = s.strain_gradient(x);
    const auto g2 = s.strain_hessian(x);
    const auto xi = s.mixed_hessian(x);
    const double h = 1e-6;
    const mat<D, double> I = mat<D, double>::Identity();

    // Virial = -(1/V) sym dU/dF; central forces make dU/dF symmetric.
    CHECK((s.stress(x) + g1 / s.volume()).norm() <= 1e-13 * g1.norm());
    CHECK((g1 - g1.transpose()).norm() <= 1e-13 * g1.norm());

    double err1 = 0, err2 = 0, err3 = 0, scale2 = g2.norm(), scale3 = xi.norm();
    for (int c = 0; c < D; ++c)
        for (int d = 0; d < D; ++d) {
            const mat<D, double> E = unit<D>(c, d);
            // dU/dF_cd from U.
            auto energy_at = [&](double t) {
                auto sc = s;
                Eigen::VectorXd y = x;
                sc.deform(y, I + t * E);
                return sc.energy(y);
            };
            const double fd1 = (energy_at(h) - energy_at(-h)) / (2 * h);
            err1 = std::max(err1, std::abs(fd1 - g1(c, d)) / g1.norm());
            // d2U/dF_ab dF_cd from dU/dF.
            const mat<D, double> dg = (reference_strain_gradient(s, x, I + h * E) -
                                       reference_strain_gradient(s, x, I - h * E)) /
                                      (2 * h);
            for (int a = 0; a < D; ++a)
                for (int b = 0; b < D; ++b)
                    err2 = std::max(err2, std::abs(dg(a, b) - g2(a * D + b, c * D + d)) / scale2);
            // Xi(:, cd) from the gradient: dU/dx_ref = F^T g(F x).
            auto ref_gradient = [&](double t) {
                auto sc = s;
                Eigen::VectorXd y = x, g(s.dof());
                const mat<D, double> F = I + t * E;
                sc.deform(y, F);
                sc.energy_gradient(y, g);
                Eigen::Map<Eigen::Matrix<double, D, Eigen::Dynamic>> gm(g.data(), D, n);
                gm = F.transpose() * gm;
                return Eigen::VectorXd(g);
            };
            const Eigen::VectorXd dxi = (ref_gradient(h) - ref_gradient(-h)) / (2 * h);
            err3 = std::max(err3, (dxi - xi.col(c * D + d)).cwiseAbs().maxCoeff() / scale3);
        }
    CHECK(err1 < 1e-7);
    CHECK(err2 < 1e-7);
    CHECK(err3 < 1e-7);

    // Rotation structure used by stress_minus_energy: G2_abcd - G2_bacd = d_ac G1_bd - d_bc G1_ad.
    double err4 = 0;
    for (int a = 0; a < D; ++a)
        for (int b = 0; b < D; ++b)
            for (int c = 0; c < D; ++c)
                for (int d = 0; d < D; ++d) {
                    const double lhs = g2(a * D + b, c * D + d) - g2(b * D + a, c * D + d);
                    const double rhs = (a == c ? g1(b, d) : 0.0) - (b == c ? g1(a, d) : 0.0);
                    err4 = std::max(err4, std::abs(lhs - rhs));
                }
    CHECK(err4 <= 1e-12 * scale2);
}

} // namespace

TEST_CASE_TEMPLATE("strain derivatives of the pair term match finite differences", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    const double phi = D == 2 ? 0.9 : 0.72;
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
        CAPTURE(seed);
        SUBCASE("harmonic, N = 40") {
            check_derivatives<D, harmonic>(40, phi, seed);
        }
        SUBCASE("hertzian, N = 40") {
            check_derivatives<D, hertzian>(40, phi, seed);
        }
        SUBCASE("harmonic, N = 16: several images of a pair") {
            check_derivatives<D, harmonic>(16, phi, seed);
        }
    }
}

TEST_CASE_TEMPLATE("strain directions reproduce the paper's elementary strains", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    for (int m = 0; m < voigt_size<D>; ++m) {
        const mat<D, double> E = elastic::strain_direction<D, double>(m);
        // The Voigt strain of sym(E_m) is the unit vector e_m (engineering shears).
        const mat<D, double> eps = (E + E.transpose()) / 2;
        const voigt_vector<D, double> v = strain_to_voigt<D, double>(eps);
        CHECK((v - voigt_vector<D, double>::Unit(m)).norm() == 0.0); // exact: halves of 1
        // F = I + Gamma_m^T with Gamma_m = s_m gamma E_m^T.
        const double g = 1e-3;
        CHECK(
            (elementary_strain<D, double>(m, g).transpose() - elementary_strain_sign<D>(m) * g * E)
                .norm() <= 1e-15 * g);
    }
}
