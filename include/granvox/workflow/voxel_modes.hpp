/// @file voxel_modes.hpp  The zero modes of an empty flexible voxel (paper Fig. 1c): the Hessian
/// of its shape energy over the vertex coordinates (its dynamical matrix, paper Eq. (4)), its
/// sorted eigenvalues, how many zero modes are rigid-body motions, and the remaining (shear) zero
/// mode with its overlap with the simple shear of the FLEX plane. What `granvox voxel-modes` and
/// `granvox.voxel_modes` report (voxel_modes_report).
///
/// The voxel is a scene of no grains: basic_scene<flexible_walls<D>, shape_term<D>>, every vertex
/// free, so its Hessian is the shape energy's alone.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "granvox/boundary/walls.hpp"
#include "granvox/energy/shape_term.hpp"
#include "granvox/scene/basic_scene.hpp"

namespace granvox::workflow {

/// What voxel_modes() finds.
template <int D>
struct voxel_modes_result {
    int dof = 0;                 ///< D x vertices
    Eigen::VectorXd eigenvalues; ///< of the dynamical matrix, ascending
    int zero_modes = 0;          ///< |eigenvalue| <= 1e-10 max |eigenvalue|
    int rigid_modes = 0;         ///< of them, the rank within the rigid-body motions
    int shear_modes = 0;         ///< the rest: zero-energy deformations
    double shear_overlap =
        0; ///< |first deformation mode . plane shear| / |plane shear| (0 if none)
    Eigen::Matrix<double, D, Eigen::Dynamic> vertices;   ///< the voxel's vertices at rest
    Eigen::Matrix<double, D, Eigen::Dynamic> shear_mode; ///< the first deformation zero mode
};

/// The modes of the empty FLEX voxel of edge matrix h whose faces normal to `plane` (3D) carry no
/// diagonal springs (2D: no plane; pass voxel_plane::xy).
template <int D>
voxel_modes_result<D> voxel_modes(const mat<D, double>& h, voxel_plane plane) {
    flexible_walls<D> w = flexible_walls<D>::voxel(h);
    shape_term<D, double> shape(w.mesh(), plane);
    basic_scene<flexible_walls<D>, shape_term<D, double>> s(std::move(w), Eigen::VectorXd(0),
                                                            std::move(shape));
    const Eigen::VectorXd x =
        s.set_free(Eigen::VectorXd(0), std::vector<bool>(std::size_t(s.vertices()), true));
    const int nv = s.vertices(), n = D * nv;
    const Eigen::MatrixXd H = Eigen::MatrixXd(s.hessian(x));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
    voxel_modes_result<D> r;
    r.dof = n;
    r.eigenvalues = es.eigenvalues();
    const double scale = r.eigenvalues.cwiseAbs().maxCoeff();
    std::vector<int> zero;
    for (int k = 0; k < n; ++k)
        if (std::abs(r.eigenvalues[k]) <= 1e-10 * scale)
            zero.push_back(k);
    r.zero_modes = int(zero.size());
    Eigen::MatrixXd N(n, Eigen::Index(zero.size()));
    for (std::size_t k = 0; k < zero.size(); ++k)
        N.col(Eigen::Index(k)) = es.eigenvectors().col(zero[k]);

    // Rigid-body motions about the centre: D translations, D (D - 1) / 2 rotations.
    const Eigen::Matrix<double, D, Eigen::Dynamic> p = s.vertex_positions(x);
    r.vertices = p;
    const vec<D, double> c = p.rowwise().mean();
    const int nr = D * (D + 1) / 2;
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, nr);
    int col = 0;
    for (int a = 0; a < D; ++a, ++col)
        for (int v = 0; v < nv; ++v)
            R(D * v + a, col) = 1;
    for (int a = 0; a < D; ++a)
        for (int b = a + 1; b < D; ++b, ++col)
            for (int v = 0; v < nv; ++v) {
                R(D * v + a, col) = p(b, v) - c[b];
                R(D * v + b, col) = -(p(a, v) - c[a]);
            }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(R);
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, nr);
    // Rigid modes in the null space: the rank of Q^T N; the rest of N is deformation.
    const Eigen::MatrixXd rest = N - Q * (Q.transpose() * N);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd_rigid(Q.transpose() * N);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd_rest(rest, Eigen::ComputeThinU);
    for (Eigen::Index k = 0; k < svd_rigid.singularValues().size(); ++k)
        r.rigid_modes += svd_rigid.singularValues()[k] > 1e-6;
    for (Eigen::Index k = 0; k < svd_rest.singularValues().size(); ++k)
        r.shear_modes += svd_rest.singularValues()[k] > 1e-6;
    // The first deformation zero mode, and its overlap with the simple shear x_a += x_b of the
    // plane (a, b) (made orthogonal to the rigid motions).
    Eigen::VectorXd mode = Eigen::VectorXd::Zero(n);
    if (r.shear_modes > 0)
        mode = svd_rest.matrixU().col(0);
    const int nz = normal_axis(plane);
    const int a = D == 2 ? 0 : (nz + 1) % 3, b = D == 2 ? 1 : (nz + 2) % 3;
    Eigen::VectorXd shear = Eigen::VectorXd::Zero(n);
    for (int v = 0; v < nv; ++v)
        shear[D * v + a] = p(b, v) - c[b];
    shear -= Q * (Q.transpose() * shear);
    r.shear_overlap = r.shear_modes > 0 ? std::abs(mode.dot(shear)) / shear.norm() : 0.0;
    r.shear_mode = Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>>(mode.data(), D, nv);
    return r;
}

/// The report of `granvox voxel-modes --json` and of `granvox.voxel_modes`: the result, the
/// plane's name ("xy" in 2D) and the voxel's angles in degrees.
template <int D>
nlohmann::json voxel_modes_report(const voxel_modes_result<D>& r, const std::string& plane,
                                  const std::vector<double>& angles) {
    nlohmann::json j = {{"command", "voxel-modes"},
                        {"dimension", D},
                        {"plane", D == 3 ? plane : std::string("xy")},
                        {"angles", angles},
                        {"dof", r.dof},
                        {"zero_modes", r.zero_modes},
                        {"rigid_modes", r.rigid_modes},
                        {"shear_modes", r.shear_modes},
                        {"shear_overlap", r.shear_overlap}};
    j["eigenvalues"] = std::vector<double>(r.eigenvalues.data(), r.eigenvalues.data() + r.dof);
    nlohmann::json verts = nlohmann::json::array(), m = nlohmann::json::array();
    for (Eigen::Index v = 0; v < r.vertices.cols(); ++v) {
        verts.push_back(
            std::vector<double>(r.vertices.col(v).data(), r.vertices.col(v).data() + D));
        m.push_back(
            std::vector<double>(r.shear_mode.col(v).data(), r.shear_mode.col(v).data() + D));
    }
    j["vertices"] = verts;
    j["shear_mode"] = m;
    return j;
}

} // namespace granvox::workflow
