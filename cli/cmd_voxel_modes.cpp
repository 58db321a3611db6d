/// @file cmd_voxel_modes.cpp  `granvox voxel-modes`: the dynamical matrix of an empty flexible
/// voxel (the Hessian of its shape energy over the vertex coordinates, paper Eq. (4)), its sorted
/// eigenvalues, how many zero modes are rigid-body motions, and the remaining (shear) zero mode.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "boundary_common.hpp"

namespace granvox::cli {

namespace {

struct modes_options {
    int dim = 3;
    bool json = false;
    boundary_options b;
};

template <int D>
int modes_run(const modes_options& o) {
    // An empty voxel: one grain of negligible radius at the centre touches no wall, so the
    // Hessian of the shape term alone is the voxel's dynamical matrix.
    const mat<D, double> h = voxel_shape_matrix<D>(o.b);
    flexible_walls<D> w = flexible_walls<D>::voxel(h);
    w.shape() = wall_shape<D, double>::flex(w.mesh(), o.b.plane);
    flexible_scene<D> s(w, Eigen::VectorXd::Constant(1, 1e-6));
    Eigen::VectorXd x = h * vec<D, double>::Constant(0.5);
    x = s.set_free(x, std::vector<bool>(std::size_t(s.vertices()), true));
    std::vector<Eigen::Triplet<double>> t;
    s.template visit_term<2>(x, [&](auto& term, const auto& v) { term.add_hessian(v, t); });
    Eigen::SparseMatrix<double> hs(s.dof(), s.dof());
    hs.setFromTriplets(t.begin(), t.end());
    const int nv = s.vertices(), n = D * nv;
    const Eigen::MatrixXd H = Eigen::MatrixXd(hs).bottomRightCorner(n, n);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
    const Eigen::VectorXd ev = es.eigenvalues();
    const double scale = ev.cwiseAbs().maxCoeff();
    std::vector<int> zero;
    for (int k = 0; k < n; ++k)
        if (std::abs(ev[k]) <= 1e-10 * scale)
            zero.push_back(k);
    Eigen::MatrixXd N(n, Eigen::Index(zero.size()));
    for (std::size_t k = 0; k < zero.size(); ++k)
        N.col(Eigen::Index(k)) = es.eigenvectors().col(zero[k]);

    // Rigid-body motions about the centre: D translations, D (D - 1) / 2 rotations.
    const Eigen::Matrix<double, D, Eigen::Dynamic> p = s.boundary().vertices();
    const vec<D, double> c = p.rowwise().mean();
    const int nr = D * (D + 1) / 2;
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, nr);
    int col = 0;
    for (int a = 0; a < D; ++a, ++col)
        for (int v = 0; v < nv; ++v)
            R(D * v + a, col) = 1;
    for (int a = 0; a < D; ++a)
        for (int b2 = a + 1; b2 < D; ++b2, ++col)
            for (int v = 0; v < nv; ++v) {
                R(D * v + a, col) = p(b2, v) - c[b2];
                R(D * v + b2, col) = -(p(a, v) - c[a]);
            }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(R);
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, nr);
    // Rigid modes in the null space: the rank of Q^T N; the rest of N is deformation.
    const Eigen::MatrixXd rest = N - Q * (Q.transpose() * N);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd_rigid(Q.transpose() * N);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd_rest(rest, Eigen::ComputeThinU);
    int rigid = 0, soft = 0;
    for (Eigen::Index k = 0; k < svd_rigid.singularValues().size(); ++k)
        rigid += svd_rigid.singularValues()[k] > 1e-6;
    for (Eigen::Index k = 0; k < svd_rest.singularValues().size(); ++k)
        soft += svd_rest.singularValues()[k] > 1e-6;
    // The first deformation zero mode, and its overlap with the simple shear x_a += x_b of the
    // plane (a, b) (made orthogonal to the rigid motions).
    Eigen::VectorXd mode = Eigen::VectorXd::Zero(n);
    if (soft > 0)
        mode = svd_rest.matrixU().col(0);
    const int nz = normal_axis(o.b.plane);
    const int a = D == 2 ? 0 : (nz + 1) % 3, bb = D == 2 ? 1 : (nz + 2) % 3;
    Eigen::VectorXd shear = Eigen::VectorXd::Zero(n);
    for (int v = 0; v < nv; ++v)
        shear[D * v + a] = p(bb, v) - c[bb];
    shear -= Q * (Q.transpose() * shear);
    const double overlap = soft > 0 ? std::abs(mode.dot(shear)) / shear.norm() : 0.0;

    if (o.json) {
        nlohmann::json j = {{"command", "voxel-modes"},
                            {"dimension", D},
                            {"plane", D == 3 ? o.b.plane_name : std::string("xy")},
                            {"angles", o.b.angle_values},
                            {"dof", n},
                            {"zero_modes", int(zero.size())},
                            {"rigid_modes", rigid},
                            {"shear_modes", soft},
                            {"shear_overlap", overlap}};
        j["eigenvalues"] = std::vector<double>(ev.data(), ev.data() + n);
        nlohmann::json verts = nlohmann::json::array(), m = nlohmann::json::array();
        for (int v = 0; v < nv; ++v) {
            verts.push_back(std::vector<double>(p.col(v).data(), p.col(v).data() + D));
            m.push_back(std::vector<double>(mode.data() + D * v, mode.data() + D * v + D));
        }
        j["vertices"] = verts;
        j["shear_mode"] = m;
        print_json(j);
    } else {
        std::printf("# granvox voxel-modes: empty FLEX voxel, %dD, %d coordinates, springs off "
                    "the diagonals of the %s faces\n",
                    D, n, D == 3 ? o.b.plane_name.c_str() : "(none: 2D)");
        std::printf("eigenvalues:");
        for (int k = 0; k < n; ++k)
            std::printf(" %.6g", ev[k]);
        std::printf("\nzero modes: %zu (rigid body %d, deformation %d; expected %d + 1)\n",
                    zero.size(), rigid, soft, nr);
        std::printf("overlap of the deformation mode with the %s simple shear: %.12f\n",
                    D == 3 ? o.b.plane_name.c_str() : "xy", overlap);
    }
    return exit_ok;
}

} // namespace

int run_voxel_modes(std::span<char*> args) {
    return guarded("voxel-modes", [&] {
        modes_options o;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "dim", po::value(&o.dim)->default_value(3),
            "dimension, 2 or 3")("plane", po::value(&o.b.plane_name)->default_value("xy"),
                                 "3D: the faces whose diagonals carry no spring: xy | xz | yz")(
            "shape", po::value(&o.b.shape_name)->default_value("cubic"),
            "cubic | rhombohedral | triclinic (3D)")("angles", po::value(&o.b.angles),
                                                     "voxel angles in degrees instead of --shape");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm,
                           "granvox voxel-modes --dim D [--plane xy|xz|yz] [--shape S] "
                           "[--angles A,B,C] [--json]"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        if (o.dim != 2 && o.dim != 3)
            throw usage_error("--dim must be 2 or 3, got " + std::to_string(o.dim));
        o.b.kind_name = "flex";
        finish_boundary_options(o.b, o.dim);
        return o.dim == 2 ? modes_run<2>(o) : modes_run<3>(o);
    });
}

} // namespace granvox::cli
