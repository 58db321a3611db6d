/// @file voxel_modes.test.cpp  The zero modes of an empty FLEX voxel (workflow/voxel_modes.hpp):
/// D (D + 1) / 2 rigid-body modes plus one shear mode for every voxel shape and FLEX plane (paper
/// Fig. 1c), and the shear mode against an independent route: the shape energy along it grows
/// as the fourth power of the amplitude, along a random direction as the square.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "granvox/workflow/voxel_modes.hpp"
#include "support/configs.hpp"

using namespace granvox;

namespace {

/// The shape energy of the empty voxel of h with its vertices at p.
template <int D>
double shape_energy(const mat<D, double>& h, voxel_plane plane,
                    const Eigen::Matrix<double, D, Eigen::Dynamic>& p) {
    flexible_walls<D> w = flexible_walls<D>::voxel(h);
    shape_term<D, double> shape(w.mesh(), plane);
    basic_scene<flexible_walls<D>, shape_term<D, double>> s(std::move(w), Eigen::VectorXd(0),
                                                            std::move(shape));
    Eigen::VectorXd x =
        s.set_free(Eigen::VectorXd(0), std::vector<bool>(std::size_t(s.vertices()), true));
    x = Eigen::Map<const Eigen::VectorXd>(p.data(), p.size());
    return s.energy(x);
}

} // namespace

TEST_CASE_TEMPLATE("an empty FLEX voxel has its rigid-body modes and one shear mode", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    std::vector<voxel_shape> shapes = {voxel_shape::cubic};
    std::vector<voxel_plane> planes = {voxel_plane::xy};
    if constexpr (D == 3) {
        shapes = {voxel_shape::cubic, voxel_shape::rhombohedral, voxel_shape::triclinic};
        planes = {voxel_plane::xy, voxel_plane::xz, voxel_plane::yz};
    }
    std::mt19937_64 rng(3);
    std::normal_distribution<double> normal;
    for (const auto shape : shapes)
        for (const auto plane : planes) {
            const mat<D, double> h = voxel_cell<D, double>(voxel_angles<D>(shape));
            const auto r = workflow::voxel_modes<D>(h, plane);
            CHECK(r.dof == D * (1 << D));
            CHECK(r.rigid_modes == D * (D + 1) / 2);
            CHECK(r.shear_modes == 1);
            CHECK(r.zero_modes == r.rigid_modes + r.shear_modes);
            CHECK(r.eigenvalues[r.zero_modes] > 1e-3 * r.eigenvalues.cwiseAbs().maxCoeff());
            if (shape == voxel_shape::cubic)
                CHECK(r.shear_overlap > 0.999); // the plane's simple shear
            // Along the mode U grows as t^4 (a zero mode of the Hessian), along a random
            // direction as t^2: halving t divides the first by 16, the second by 4.
            const double u0 = shape_energy<D>(h, plane, r.vertices);
            CHECK(std::abs(u0) < 1e-20);
            Eigen::Matrix<double, D, Eigen::Dynamic> random(D, r.vertices.cols());
            for (Eigen::Index k = 0; k < random.size(); ++k)
                random.data()[k] = normal(rng);
            random /= random.norm();
            auto along = [&](const Eigen::Matrix<double, D, Eigen::Dynamic>& m, double t) {
                return shape_energy<D>(h, plane, r.vertices + t * m);
            };
            const double t = 1e-2;
            CHECK(along(random, t) > 1e-7);
            CHECK(along(random, t) / along(random, t / 2) == doctest::Approx(4).epsilon(0.05));
            CHECK(along(r.shear_mode, t) > 0);
            CHECK(along(r.shear_mode, t) / along(r.shear_mode, t / 2) ==
                  doctest::Approx(16).epsilon(0.05));
        }
}
