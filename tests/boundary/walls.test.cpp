/// @file walls.test.cpp  Walled scenes (boundary/walls.hpp, energy/wall_term.hpp,
/// energy/shape_term.hpp) in 2D and 3D: the voxel mesh, every energy term through the generic
/// checker (support/term_check.hpp) and an automatic-differentiation route, the zero modes of the
/// empty flexible voxel, one grain squeezed in a cubic voxel against its closed-form C, and
/// linear response against the paper's finite strain for fixed and flexible walls, damped
/// Newton against FIRE 2.0 on walled packings, and tessellations of voxels: the shared mesh, the
/// voxels' grains kept apart, every term of a tessellation through the generic checker, a
/// homogeneous tessellation against its voxel.
#include <doctest/doctest.h>

#include <algorithm>
#include <random>
#include <set>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/AutoDiff>

#include "granvox/elastic/finite_strain.hpp"
#include "granvox/elastic/linear_response.hpp"
#include "granvox/elastic/measurement.hpp"
#include "granvox/io/scene_record.hpp"
#include "granvox/packing/tessellate.hpp"
#include "granvox/packing/voxel_start.hpp"
#include "granvox/scene/walled_scene.hpp"
#include "support/configs.hpp"
#include "support/jammed.hpp"
#include "support/relaxed_energy.hpp"
#include "support/term_check.hpp"

using namespace granvox;

namespace {

/// A voxel of edge matrix L * shape with n grains placed at random inside it (some overlapping
/// the walls and each other at packing fraction phi), vertices optionally perturbed.
template <class Scene>
std::pair<Scene, typename Scene::dof_vector> random_walled(int n, double phi, std::uint64_t seed,
                                                           const mat<Scene::dim, double>& shape) {
    constexpr int D = Scene::dim;
    const auto r = bidisperse_radii<double>(n);
    const mat<D, double> h = cell_for_fraction<D, double>(r, phi, shape);
    Scene s(Scene::boundary_type::voxel(h), r);
    return {s, random_positions<D, double>(h, n, seed)};
}

template <int D>
mat<D, double> triclinic() {
    if constexpr (D == 2)
        return voxel_cell<2, double>({70.0});
    else
        return voxel_cell<3, double>(voxel_angles<3>(voxel_shape::triclinic));
}

/// Moves every vertex by a random amount of size eps (bends faces, breaks flatness).
template <class Scene>
typename Scene::dof_vector perturb_vertices(Scene& s, const typename Scene::dof_vector& x,
                                            double eps, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-eps, eps);
    auto y = s.set_free(x, std::vector<bool>(std::size_t(s.vertices()), true));
    for (Eigen::Index k = s.grain_dof(); k < y.size(); ++k)
        y[k] += u(rng);
    return y;
}

/// Damped Newton to 1e-14: tessellations with free vertices relax in a few iterations where FIRE
/// crawls along their soft modes (docs/BENCHMARKS.md, "Damped Newton on voxels").
minimize::choice<double> newton() {
    minimize::choice<double> c;
    c.which = minimize::method::newton;
    return c;
}

} // namespace

TEST_CASE_TEMPLATE("voxel mesh: counts, inward facets, volume and the angles of the shapes", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    const mat<D, double> h = triclinic<D>();
    const auto m = voxel_mesh<D, double>(h);
    CHECK(m.vertices() == (D == 2 ? 4 : 8));
    CHECK(m.facets.size() == (D == 2 ? 4u : 12u));
    CHECK(m.edges.size() == (D == 2 ? 4u : 18u));
    CHECK(m.hinges.size() == (D == 2 ? 4u : 6u));
    CHECK(m.faces() == 2 * D);
    int diagonals = 0;
    for (const auto& e : m.edges)
        diagonals += e.diagonal_of >= 0;
    CHECK(diagonals == (D == 2 ? 0 : 6));
    const Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>> p(m.vertex[0].data(), D,
                                                                       m.vertices());
    CHECK(enclosed_volume(m, p) == doctest::Approx(h.determinant()).epsilon(1e-14));
    const vec<D, double> centre = p.rowwise().mean();
    for (const auto& f : m.facets) {
        Eigen::Matrix<double, D, D> q;
        for (int k = 0; k < D; ++k)
            q.col(k) = p.col(f.v[std::size_t(k)]);
        const vec<D, double> n = facet_normal<D, double>(q).normalized();
        // inward, at half the height of the voxel along that face's axis
        const int axis = m.face_axis[std::size_t(f.face)];
        const double height = 1.0 / h.inverse().row(axis).norm();
        CHECK((centre - q.col(0)).dot(n) == doctest::Approx(height / 2).epsilon(1e-13));
    }
    if constexpr (D == 3) {
        const auto t = voxel_cell<3, double>(voxel_angles<3>(voxel_shape::triclinic));
        auto angle = [&](int a, int b) {
            return std::acos(t.col(a).dot(t.col(b)) / (t.col(a).norm() * t.col(b).norm())) * 180.0 /
                   std::numbers::pi;
        };
        CHECK(angle(0, 1) == doctest::Approx(75.0));
        CHECK(angle(0, 2) == doctest::Approx(60.0));
        CHECK(angle(1, 2) == doctest::Approx(45.0));
        const auto flat = [] { return voxel_cell<3, double>({90.0, 10.0, 120.0}); };
        CHECK_THROWS_AS(flat(), std::invalid_argument);
    }
    const auto zero = [] {
        return voxel_cell<D, double>(std::array < double, D == 2 ? 1 : 3 > {});
    };
    CHECK_THROWS_AS(zero(), std::invalid_argument);
}

TEST_CASE_TEMPLATE("every energy term passes the generic checker", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const double tol = 2e-6;
    auto report = [&](const char* what, const test::term_errors& e) {
        INFO(what << ": gradient " << e.gradient << ", Hessian " << e.hessian
                  << ", strain gradient " << e.strain_gradient << ", strain Hessian "
                  << e.strain_hessian << ", mixed " << e.mixed);
        CHECK(e.all_nonzero());
        CHECK(e.worst() < tol);
    };
    SUBCASE("fixed walls, triclinic voxel: pair and grain-wall terms") {
        auto [s, x] = random_walled<fixed_scene<D>>(14, D == 2 ? 0.8 : 0.6, 3, triclinic<D>());
        REQUIRE(s.dof() == D * 14);
        report("pair", test::check_term<0>(s, x));
        // Held vertices: the mixed term has grain rows only, and the strain derivatives still
        // include the vertices' affine motion.
        report("grain-wall", test::check_term<1>(s, x));
    }
    SUBCASE("flexible walls, free and bent: grain-wall (both forms) and every shape term") {
        for (const wall_form form : {wall_form::per_triangle, wall_form::per_face}) {
            const auto r = bidisperse_radii<double>(10);
            const mat<D, double> h =
                cell_for_fraction<D, double>(r, D == 2 ? 0.8 : 0.6, triclinic<D>());
            flexible_scene<D> s(flexible_walls<D>::voxel(h, form), r);
            auto& shape = rest_shape(s);
            shape.volume = 1.3;
            shape.area = 0.7;
            shape.bending = 0.9;
            auto x = random_positions<D, double>(h, 10, 5);
            x = perturb_vertices(s, x, 0.05, 7);
            REQUIRE(s.free_vertices() == s.vertices());
            report("grain-wall", test::check_term<1>(s, x));
            report("shape", test::check_term<2>(s, x));
        }
    }
    SUBCASE("flat hinges and a nearly degenerate facet") {
        const auto r = bidisperse_radii<double>(4);
        const mat<D, double> h = cell_for_fraction<D, double>(r, 0.3, mat<D, double>::Identity());
        flexible_scene<D> s(flexible_walls<D>::voxel(h), r);
        auto& shape = rest_shape(s);
        shape.area = 1;
        shape.bending = 1;
        auto x = random_positions<D, double>(h, 4, 2);
        x = s.set_free(x, std::vector<bool>(std::size_t(s.vertices()), true));
        // Flat: the bending term's gradient vanishes, its Hessian and strain Hessian do not.
        {
            Eigen::VectorXd g = Eigen::VectorXd::Zero(s.dof());
            s.template visit_term<2>(x, [&](auto& t, const auto& v) { t.energy_gradient(v, g); });
            // Zero against the gradient a displacement of the voxel's size would give.
            std::vector<Eigen::Triplet<double>> trip;
            s.template visit_term<2>(x, [&](auto& t, const auto& v) { t.add_hessian(v, trip); });
            Eigen::SparseMatrix<double> hb(s.dof(), s.dof());
            hb.setFromTriplets(trip.begin(), trip.end());
            const double scale = Eigen::MatrixXd(hb).norm() * h.norm();
            CHECK(scale > 0);
            CHECK(g.norm() <= 64 * std::numeric_limits<double>::epsilon() * scale);
        }
        // Squash one face almost flat onto a line: vertex 1 towards vertex 0 (3D: a triangle of
        // near-zero area; 2D: a short segment).
        Eigen::VectorXd y = x;
        const int v1 = s.vertex_dof()[1], v0 = s.vertex_dof()[0];
        y.segment<D>(v1) = y.segment<D>(v0) + 1e-3 * (y.segment<D>(v1) - y.segment<D>(v0));
        y.segment<D>(v1)[D - 1] += 1e-4;
        const auto e = test::check_term<2>(s, y, 1e-9);
        INFO("degenerate: gradient " << e.gradient << ", Hessian " << e.hessian << ", strain "
                                     << e.strain_gradient << " " << e.strain_hessian << ", mixed "
                                     << e.mixed);
        CHECK(e.worst() < 1e-4);
    }
}

namespace {

/// Gradient and Hessian of an element's energy by AutoDiff alone (nested forward mode), with no
/// use of its hand-written gradient.
template <int N, class Energy>
std::pair<Eigen::Matrix<double, N, 1>, Eigen::Matrix<double, N, N>>
autodiff_derivatives(const Eigen::Matrix<double, N, 1>& q, Energy&& energy) {
    using inner = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;
    using outer = Eigen::AutoDiffScalar<Eigen::Matrix<inner, N, 1>>;
    Eigen::Matrix<outer, N, 1> qa;
    for (int k = 0; k < N; ++k) {
        qa[k].value() = inner(q[k], N, k);
        qa[k].derivatives() = Eigen::Matrix<inner, N, 1>::Unit(N, k);
        for (int l = 0; l < N; ++l)
            qa[k].derivatives()[l].derivatives() = Eigen::Matrix<double, N, 1>::Zero();
    }
    const outer u = energy(qa);
    Eigen::Matrix<double, N, 1> g;
    Eigen::Matrix<double, N, N> h;
    for (int k = 0; k < N; ++k) {
        g[k] = u.derivatives()[k].value();
        h.row(k) = u.derivatives()[k].derivatives().transpose();
    }
    return {g, h};
}

} // namespace

TEST_CASE_TEMPLATE("wall elements against nested automatic differentiation of their energy", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-0.2, 0.2);
    auto compare = [](const char* what, const auto& q, auto&& grad) {
        constexpr int N = std::decay_t<decltype(q)>::RowsAtCompileTime;
        Eigen::Matrix<double, N, 1> g;
        double e;
        grad(q, e, g);
        const auto h = local::jacobian<N, double>(q, [&](const auto& qa, auto& ga) {
            typename std::decay_t<decltype(qa)>::Scalar ua;
            grad(qa, ua, ga);
        });
        const auto ad = autodiff_derivatives<N>(q, [&](const auto& qa) {
            using S = typename std::decay_t<decltype(qa)>::Scalar;
            S ua;
            Eigen::Matrix<S, N, 1> ga;
            grad(qa, ua, ga);
            return ua;
        });
        // Named references, not a structured binding: doctest's INFO captures them in a lambda,
        // which Clang accepts for structured bindings only from version 16.
        const auto& gad = ad.first;
        const auto& had = ad.second;
        INFO(what << ": gradient " << (g - gad).norm() / gad.norm() << ", Hessian "
                  << (h - had).norm() / had.norm());
        REQUIRE(gad.norm() > 0);
        REQUIRE(had.norm() > 0);
        CHECK((g - gad).norm() <= 1e-13 * gad.norm());
        CHECK((h - had).norm() <= 1e-12 * had.norm());
    };
    // Grain against a facet, overlapping it.
    Eigen::Matrix<double, D*(D + 1), 1> qf;
    const mat<D, double> I = mat<D, double>::Identity();
    qf.template segment<D>(0) = vec<D, double>::Constant(0.3);
    qf[D - 1] = 0.2; // 0.2 above the plane x_{D-1} = 0
    for (int k = 0; k < D; ++k) {
        vec<D, double> p = vec<D, double>::Zero();
        if (k > 0)
            p = I.col(k - 1);
        qf.template segment<D>(D + D * k) = p;
    }
    for (int k = D; k < D * (D + 1); ++k)
        qf[k] += u(rng);
    compare("grain-facet", qf, [](const auto& q, auto& ue, auto& ge) {
        grain_facet_gradient<D>(harmonic{}, q, 0.5, 1.0, ue, ge);
    });
    compare("grain-facet (Hertz)", qf, [](const auto& q, auto& ue, auto& ge) {
        grain_facet_gradient<D>(hertzian{}, q, 0.5, 1.0, ue, ge);
    });
    // The closed-form Hessian of the walls' terms (grain_facet_hessian) against the same nested
    // differentiation of the energy: the grain overlapping the plane, behind it, and clear of it
    // (no energy, a zero Hessian).
    auto closed_form = [&](const char* what, const auto& pot, double height) {
        constexpr int N = D * (D + 1);
        auto q = qf;
        q[D - 1] = height;
        Eigen::Matrix<double, N, 1> g;
        const Eigen::Matrix<double, N, N> h = grain_facet_hessian<D, double>(pot, q, 0.5, 0.7, &g);
        const auto ad = autodiff_derivatives<N>(q, [&](const auto& qa) {
            using S = typename std::decay_t<decltype(qa)>::Scalar;
            S ua;
            Eigen::Matrix<S, N, 1> ga;
            grain_facet_gradient<D>(pot, qa, 0.5, 0.7, ua, ga);
            return ua;
        });
        const auto& gad = ad.first;
        const auto& had = ad.second;
        INFO(what << " at height " << height << ": gradient " << (g - gad).norm() << ", Hessian "
                  << (h - had).norm() << " of " << had.norm());
        CHECK((g - gad).norm() <= 1e-13 * std::max(gad.norm(), 1.0));
        CHECK((h - had).norm() <= 1e-12 * std::max(had.norm(), 1.0));
        CHECK((h - h.transpose()).norm() == 0);
        if (height > 0.5 + 0.2) // clear of the plane (the facet's vertices moved by <= 0.2)
            CHECK(h.norm() == 0);
        else
            CHECK(had.norm() > 0);
    };
    for (const double height : {0.2, -0.1, 1.0}) {
        closed_form("grain-facet", harmonic{}, height);
        closed_form("grain-facet (Hertz)", hertzian{}, height);
    }
    Eigen::Matrix<double, 2 * D, 1> qe = Eigen::Matrix<double, 2 * D, 1>::Random();
    compare("edge", qe, [](const auto& q, auto& ue, auto& ge) {
        shape::edge_gradient<D>(q, 0.8, 1.0, ue, ge);
    });
    Eigen::Matrix<double, D * D, 1> qa = Eigen::Matrix<double, D * D, 1>::Random();
    compare("area", qa, [](const auto& q, auto& ue, auto& ge) {
        shape::area_gradient<D>(q, 0.4, 1.0, ue, ge);
    });
    Eigen::Matrix<double, D*(D + 1), 1> qh;
    if constexpr (D == 3)
        qh << 0, 0, 0, 1, 0, 0, 0.3, 1, 0.1, 0.6, -1, 0.3;
    else
        qh << 1, 0.1, 0, 0, 0.2, 1;
    compare("hinge", qh, [](const auto& q, auto& ue, auto& ge) {
        shape::hinge_gradient<D>(q, D == 3 ? 0.1 : 1.4, 1.0, ue, ge);
    });
}

TEST_CASE_TEMPLATE("empty flexible voxel: rigid-body and shear zero modes", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // One grain far outside the voxel's reach would still be a grain; put a tiny one at the
    // centre that touches nothing: only the shape term acts on the vertices.
    for (const voxel_plane plane : {voxel_plane::xy, voxel_plane::xz, voxel_plane::yz}) {
        if (D == 2 && plane != voxel_plane::xy)
            continue;
        const mat<D, double> h = mat<D, double>::Identity() * 4.0;
        flexible_scene<D> s(flexible_walls<D>::voxel(h), Eigen::VectorXd::Constant(1, 0.1));
        rest_shape(s) = wall_shape<D, double>::flex(s.boundary().mesh(), plane);
        Eigen::VectorXd x = vec<D, double>::Constant(2.0);
        x = s.set_free(x, std::vector<bool>(std::size_t(s.vertices()), true));
        Eigen::MatrixXd H(s.hessian(x));
        const Eigen::MatrixXd Hv = H.bottomRightCorner(D << D, D << D);
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hv);
        const auto ev = es.eigenvalues();
        int zeros = 0;
        for (Eigen::Index k = 0; k < ev.size(); ++k)
            zeros += std::abs(ev[k]) < 1e-10 * ev.maxCoeff();
        INFO("plane " << voxel_plane_names.name(plane) << ", eigenvalues " << ev.transpose());
        CHECK(ev.size() == (D == 2 ? 8 : 24));
        CHECK(zeros == (D == 2 ? 4 : 7));
        CHECK(ev.minCoeff() > -1e-10 * ev.maxCoeff());
        // The shear zero mode is a shear in the plane: the smallest non-rigid mode of the
        // deformation gradient along (a, b), a and b the in-plane axes.
        const int nz = normal_axis(plane);
        const int a = D == 2 ? 0 : (nz + 1) % 3, b = D == 2 ? 1 : (nz + 2) % 3;
        Eigen::VectorXd shear(D << D);
        for (int v = 0; v < (1 << D); ++v) {
            const vec<D, double> p = s.boundary().vertices().col(v);
            vec<D, double> d = vec<D, double>::Zero();
            d[a] = p[b]; // x_a += gamma x_b
            shear.segment<D>(D * v) = d;
        }
        CHECK(shear.dot(Hv * shear) < 1e-10 * shear.squaredNorm() * ev.maxCoeff());
    }
}

TEST_CASE_TEMPLATE("one grain squeezed in a cubic fixed voxel: C in closed form", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // Side L < 2 r: the grain overlaps every face by delta0 = 1 - L / (2 r); beta = L / (2 r).
    // Each face stores kappa/2 delta^2 (kappa = 2 in 3D per_triangle: two triangles; 1 per_face
    // and in 2D). Under x -> F x the grain stays at the centre (inversion symmetry) at distance
    // h_a / 2 from the faces of axis a, h_a = L / |row a of F^-1|, so with the Green strain E,
    // h_a / L = 1 + E_aa - 2 (E^2)_aa + 3/2 E_aa^2 + O(E^3) and
    //   W = kappa sum_a delta_a^2 = W0 + A : E + kappa sum_a [(beta^2 - 3 delta0 beta) E_aa^2
    //       + 4 delta0 beta (E^2)_aa],  A = -2 kappa delta0 beta I.
    // Along F = I + t S (E = t sym S + t^2 S^T S / 2), d2W/dt2 = A : S^T S + 2 Q(sym S): for the
    // paper's elementary strains (uniaxial S = e_a e_a^T, simple shear S = e_a e_b^T) this gives
    // C^E_aa = 2 kappa beta^2 / V, C^E of each shear 2 kappa delta0 beta / V, all others 0, and
    // pressure p = kappa delta0 / (r L^(D-1)).
    const double r = 0.5, L = 0.96;
    const double d0 = 1 - L / (2 * r), beta = L / (2 * r), V = std::pow(L, D);
    for (const wall_form form : {wall_form::per_triangle, wall_form::per_face}) {
        const double kappa = D == 3 && form == wall_form::per_triangle ? 2 : 1;
        fixed_scene<D> s(fixed_walls<D>::voxel(mat<D, double>::Identity() * L, form),
                         Eigen::VectorXd::Constant(1, r));
        const Eigen::VectorXd x = vec<D, double>::Constant(L / 2);
        CHECK(s.pressure(x) == doctest::Approx(kappa * d0 / (r * std::pow(L, D - 1))));
        const auto lr = elastic::linear_response(s, x);
        REQUIRE(lr.ok);
        CHECK(lr.rattlers == 0);
        CHECK(lr.contacts == 2 * D);
        voigt_matrix<D, double> expected = voigt_matrix<D, double>::Zero();
        for (int m = 0; m < voigt_size<D>; ++m)
            expected(m, m) = m < D ? 2 * kappa * beta * beta / V : 2 * kappa * d0 * beta / V;
        INFO(lr.C_energy);
        CHECK((lr.C_energy - expected).norm() <= 1e-12 * expected.norm());
    }
}

namespace {

/// n grains jammed to pressure p in a voxel of the given shape (fast protocol, FIRE 2.0 or the
/// chosen minimiser to max force 1e-14); flexible walls relax with every vertex free, then are
/// held (the paper's FLEX).
template <class Scene>
std::pair<Scene, Eigen::VectorXd> jammed_voxel(int n, double p, std::uint64_t seed,
                                               const mat<Scene::dim, double>& shape,
                                               minimize::method m = minimize::method::fire2) {
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = p;
    prm.minimiser.which = m;
    auto [s, x] =
        voxel_start<Scene>(bidisperse_radii<double>(n), prm.fast_phi_start_3d, shape, seed);
    const auto res = jam(s, x, prm);
    REQUIRE_MESSAGE(res.converged, res.diagnosis);
    if constexpr (Scene::boundary_type::flexible)
        x = s.hold_vertices(x);
    return {s, x};
}

template <class Scene>
void check_methods_agree(Scene& s, const Eigen::VectorXd& x, double tol,
                         minimize::method relax = minimize::method::fire2) {
    const auto lr = elastic::linear_response(s, x);
    REQUIRE_MESSAGE(lr.ok, lr.diagnosis);
    elastic::finite_strain_params<double> fp; // central at 1e-6: O(gamma^2) truncation, and
    fp.gamma = 1e-6;                          // the 1e-14 force residual is 1e-8 of the response
    fp.relax.which = relax;
    fp.scheme = elastic::difference::central;
    const auto fs = elastic::finite_strain(s, x, fp);
    REQUIRE_MESSAGE(fs.ok, fs.diagnosis);
    for (const auto def : {elastic::definition::energy, elastic::definition::stress}) {
        const double err = (lr.C(def) - fs.C(def)).norm() / lr.C(def).norm();
        INFO("definition " << int(def) << ": LR\n" << lr.C(def) << "\nFS\n" << fs.C(def));
        CHECK(err < tol);
    }
}

/// C^E is the Hessian of the relaxed total energy, the walls' shape energy included: second
/// differences of fully relaxed energies at strains +-1e-5 (Newton to 1e-13). Where the walls
/// have a shape energy, C^S - C^E is not the pre-stress term of the grains' stress alone: the
/// springs that the strain stretches are in C^E and not in the grains' stress.
template <class Scene>
void check_energy_definition(Scene& s, const Eigen::VectorXd& x) {
    constexpr int D = Scene::dim;
    const auto lr = elastic::linear_response(s, x);
    REQUIRE_MESSAGE(lr.ok, lr.diagnosis);
    CHECK(elastic::asymmetry<D, double>(lr.C_energy) < 1e-12);
    auto relax = newton();
    relax.force_tol = 1e-13;
    test::check_relaxed_energy_hessian(s, x, lr.C_energy, 1e-5, 1e-5, [&](auto& sc, auto& y) {
        return minimize::run(sc, y, relax).converged();
    });
    const voigt_matrix<D, double> prestress = elastic::stress_minus_energy<D, double>(lr.stress);
    const double gap = (lr.C_stress - lr.C_energy - prestress).norm() / lr.C_energy.norm();
    if constexpr (Scene::has_structure_terms)
        CHECK(gap > 1e-3);
    else
        CHECK(gap < 1e-10);
}

} // namespace

TEST_CASE_TEMPLATE("jammed in fixed and flexible voxels: contacts, and linear response equals "
                   "finite strain",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    SUBCASE("fixed, triclinic") {
        auto [s, x] = jammed_voxel<fixed_scene<D>>(12, 1e-3, 1, triclinic<D>());
        CHECK(s.pressure(x) == doctest::Approx(1e-3).epsilon(1e-3));
        const auto net = contact_network_of(s, x);
        CHECK(net.zero_modes == 0);
        CHECK(net.n_wall_contacts > 0);
        CHECK(net.isostatic_count() == D * net.n_active() + 1);
        // Jammed: at least the isostatic count, counted again from the contact list (pairs and
        // wall contacts of non-rattlers).
        long counted = 0;
        for (const auto& c : s.contacts(x))
            counted +=
                !net.rattler[std::size_t(c.i)] && (c.wall() || !net.rattler[std::size_t(c.j)]);
        CHECK(counted == net.n_contacts);
        CHECK(counted - (D * net.n_active() + 1) == net.excess());
        CHECK(net.excess() >= 0);
        check_methods_agree(s, x, 1e-6);
        check_energy_definition(s, x);
        // The fast protocol's Newton steps use the affine pressure slope: walls included.
        CHECK(affine_pressure_slope(s, x) ==
              doctest::Approx(test::affine_slope_difference(s, x)).epsilon(1e-5));
    }
    SUBCASE("flexible, cubic: vertices relaxed to the target, then held") {
        // (3D: 6 grains; FIRE needs ~10^6 iterations to bring a 12-grain FLEX voxel with its
        // free vertices to 1e-14, docs/BENCHMARKS.md)
        auto [s, x] =
            jammed_voxel<flexible_scene<D>>(D == 3 ? 6 : 12, 1e-3, 2, mat<D, double>::Identity());
        CHECK(s.free_vertices() == 0);
        // The walls carry the load: their springs are stretched (rest shape dilated with the
        // packing), so the shape energy is positive.
        const double uw =
            s.template visit_term<2>(x, [](auto& t, const auto& v) { return t.energy(v); });
        CHECK(uw > 0);
        check_methods_agree(s, x, 1e-6);
        check_energy_definition(s, x);
        // Half the vertices free (those off the face x = min): the shape energy enters the
        // relaxation, and both methods still agree.
        std::vector<bool> mask(std::size_t(s.vertices()));
        for (int v = 0; v < s.vertices(); ++v)
            mask[std::size_t(v)] = (v & 1) != 0;
        Eigen::VectorXd y = s.set_free(x, mask);
        const auto rel = minimize::run(s, y, minimize::choice<double>{});
        REQUIRE(rel.converged());
        check_methods_agree(s, y, 1e-6);
        check_energy_definition(s, y);
    }
}

TEST_CASE_TEMPLATE("damped Newton jams a flexible voxel to a minimum and finds FIRE's minimum", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    SUBCASE("flexible, 12 grains, every vertex free while jamming (FIRE's slow case)") {
        auto [s, x] = jammed_voxel<flexible_scene<D>>(12, 1e-4, 3, mat<D, double>::Identity(),
                                                      minimize::method::newton);
        CHECK(s.pressure(x) == doctest::Approx(1e-4).epsilon(1e-3));
        Eigen::VectorXd g(x.size());
        s.energy_gradient(x, g);
        CHECK(g.lpNorm<Eigen::Infinity>() <= 1e-14);
        // A minimum, not a saddle: no eigenvalue of the Hessian below round-off (rattlers give
        // exact zeros).
        const Eigen::MatrixXd H = s.hessian(x).toDense();
        const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues();
        CHECK(ev.minCoeff() >= -1e-9 * ev.maxCoeff());
        CHECK(ev.maxCoeff() > 0.1);
        // Its walls moved almost affinely (the soft shear, a few per cent of volume): far from
        // the voxel's corners, close to the parallelepiped fitted to them. Re-seated there and
        // relaxed with the walls held (reseat_voxel), it is a voxel packing that tiles: a
        // homogeneous tessellation, exterior held, reproduces it alone in those walls.
        const Eigen::MatrixXd b = s.vertex_positions(x);
        const auto corners = voxel_mesh<D, double>(s.boundary().geometry().cell());
        double off = 0;
        for (int v = 0; v < corners.vertices(); ++v)
            off = std::max(off, (b.col(v) - corners.vertex[std::size_t(v)]).norm());
        const auto fit = fit_parallelepiped<D, double>(b);
        INFO("vertices " << off << " from the corners, " << fit.distance << " from the fit");
        CHECK(fit.distance <= voxel_fit_tolerance * s.radius().minCoeff());
        CHECK(fit.distance * 5 < off);
        const Eigen::Matrix<double, D, Eigen::Dynamic> at =
            Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>>(x.data(), D, s.size());
        const auto seated = reseat_voxel<D, double>(at, s.radius(), b);
        REQUIRE(seated.relaxation.converged());
        CHECK(seated.packing.h == fit.h);
        // (grains follow their walls: they move by about the fit's distance)
        CHECK((seated.packing.x - (at.colwise() - fit.origin)).cwiseAbs().maxCoeff() <
              4 * fit.distance);
        const auto alone = measure_voxel(seated.packing, fit.h, elastic::measure_params<double>{});
        const auto sim = simulate_tessellation<D, double>(
            {seated.packing}, std::vector<int>(std::size_t(lattice_cells<D>(2)), 0), 2);
        CHECK(sim.relaxation.converged());
        CHECK_FALSE(sim.unjammed);
        CHECK((sim.m.C() - alone.C()).norm() <= 1e-9 * alone.C().norm());
    }
    SUBCASE("fixed, triclinic: from a perturbed jammed packing both reach the same minimum") {
        auto [s, x0] = jammed_voxel<fixed_scene<D>>(12, 1e-3, 1, triclinic<D>());
        const auto net = contact_network_of(s, x0);
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> u(-1e-5, 1e-5);
        Eigen::VectorXd start = x0;
        for (Eigen::Index k = 0; k < start.size(); ++k)
            start[k] += u(rng);
        Eigen::VectorXd xf = start, xn = start;
        minimize::choice<double> c;
        const auto rf = minimize::run(s, xf, c);
        c.which = minimize::method::newton;
        const auto rn = minimize::run(s, xn, c);
        REQUIRE(rf.converged());
        REQUIRE(rn.converged());
        double worst = 0; // over the grains that carry load (rattlers have no force to follow)
        for (int i = 0; i < int(s.size()); ++i)
            if (!net.rattler[std::size_t(i)])
                worst = std::max(
                    worst, Eigen::VectorXd((xf - xn).segment(D * i, D)).lpNorm<Eigen::Infinity>());
        CHECK(worst < 1e-10);
        CHECK(rn.iterations * 20 < rf.iterations);
    }
}

TEST_CASE_TEMPLATE("the parallelepiped fitted to a voxel's walls", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const mat<D, double> h = 1.3 * triclinic<D>();
    vec<D, double> t = vec<D, double>::LinSpaced(0.2, -0.1);
    const auto mesh = voxel_mesh<D, double>(h);
    Eigen::Matrix<double, D, Eigen::Dynamic> b(D, mesh.vertices());
    for (int v = 0; v < mesh.vertices(); ++v)
        b.col(v) = t + mesh.vertex[std::size_t(v)];
    const auto exact = fit_parallelepiped<D, double>(b);
    CHECK((exact.h - h).norm() <= 1e-14 * h.norm());
    CHECK((exact.origin - t).norm() <= 1e-14);
    CHECK(exact.distance <= 1e-14);
    // One vertex moved by 0.1 off the parallelepiped: no affine map explains it. The fit is
    // linear least squares on the 2^D corners with D + 1 parameters per coordinate, each corner
    // of leverage (D + 1) / 2^D, so the moved vertex keeps 1 - (D + 1) / 2^D of its move (the
    // largest residual: the others keep at most a quarter).
    b(0, 0) += 0.1;
    const auto moved = fit_parallelepiped<D, double>(b);
    CHECK(moved.distance == doctest::Approx(0.1 * (1 - (D + 1) / std::pow(2.0, D))).epsilon(1e-12));
    const Eigen::Matrix<double, D, Eigen::Dynamic> three = b.leftCols(3);
    auto fit_three = [&] { return fit_parallelepiped<D, double>(three); };
    CHECK_THROWS_AS(fit_three(), std::invalid_argument);
}

TEST_CASE_TEMPLATE("a non-finite coordinate gives a non-finite energy, in walls and in PBC", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto [s, x] = random_walled<fixed_scene<D>>(80, 0.5, 9, mat<D, double>::Identity());
    const auto r = bidisperse_radii<double>(80);
    const auto box = cube_for_fraction<D, double>(r, 0.5);
    periodic_scene<D> p(box, r);
    Eigen::VectorXd y = random_positions<D, double>(box, 80, 9), g;
    REQUIRE(std::isfinite(s.energy_gradient(x, g)));
    REQUIRE(std::isfinite(p.energy_gradient(y, g)));
    x[7] = std::numeric_limits<double>::quiet_NaN();
    y[7] = std::numeric_limits<double>::quiet_NaN();
    CHECK(std::isnan(s.energy_gradient(x, g))); // the grain does not silently drop out
    CHECK(std::isnan(p.energy_gradient(y, g)));
    const auto res = minimize::run(p, y, minimize::choice<double>{});
    CHECK(res.stat == minimize::status::non_finite);
    // Measuring or recording such a state is refused, naming the grain (issue 31: its pairs
    // compared false, so it looked balanced and alone, C = 0 and ok).
    y[7] = std::numeric_limits<double>::quiet_NaN();
    const std::string which = "non-finite coordinate (grain " + std::to_string(7 / D) + ")";
    CHECK_THROWS_WITH_AS(elastic::measure(p, y, elastic::measure_params<double>{}),
                         doctest::Contains(which.c_str()), std::invalid_argument);
    CHECK_THROWS_WITH_AS(elastic::measure(s, x, elastic::measure_params<double>{}),
                         doctest::Contains(which.c_str()), std::invalid_argument);
    CHECK_THROWS_WITH_AS(io::record_of(s, x), doctest::Contains("non-finite coordinate"),
                         std::invalid_argument);
    // Back to finite positions, the list is rebuilt and the energy is finite again.
    x[7] = 0.5;
    CHECK(std::isfinite(s.energy_gradient(x, g)));
}

namespace {

constexpr int ipow(int b, int e) {
    return e == 0 ? 1 : b * ipow(b, e - 1);
}

} // namespace

TEST_CASE_TEMPLATE("tessellation mesh: counts, shared elements once, facets oriented into each "
                   "voxel",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const mat<D, double> h = triclinic<D>();
    for (const int n : {1, 2, 3}) {
        CAPTURE(n);
        const auto m = tessellation_mesh<D, double>(h, n);
        const int n1 = n + 1;
        CHECK(m.lattice == n);
        CHECK(m.vertices() == ipow(n1, D));
        CHECK(int(m.cells.size()) == ipow(n, D));
        CHECK(m.faces() == D * ipow(n, D - 1) * n1);
        CHECK(int(m.facets.size()) == (D - 1) * m.faces());
        CHECK(int(m.edges.size()) == (D == 3 ? 3 * n * n1 * (2 * n + 1) : 2 * n * n1));
        CHECK(int(m.hinges.size()) == (D == 3 ? 3 * n * n * n1 : 4 * n * n));
        const auto ext = exterior_vertices(m);
        CHECK(int(std::count(ext.begin(), ext.end(), false)) == ipow(n - 1, D));
        // Every edge and facet once (as a set of vertices).
        std::set<std::vector<int>> edges, facets;
        for (const auto& e : m.edges)
            edges.insert({std::min(e.a, e.b), std::max(e.a, e.b)});
        for (const auto& f : m.facets) {
            std::vector<int> v(f.v.begin(), f.v.end());
            std::sort(v.begin(), v.end());
            facets.insert(v);
        }
        CHECK(edges.size() == m.edges.size());
        CHECK(facets.size() == m.facets.size());
        // A facet belongs to one voxel (the outside) or two, flipped in exactly one; each voxel
        // sees its facets' normals pointing to its centre; the voxels fill n^D det h.
        const Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>> p(m.vertex[0].data(), D,
                                                                           m.vertices());
        std::vector<int> uses(m.facets.size()), flips(m.facets.size());
        for (const auto& c : m.cells) {
            REQUIRE(c.vertices.size() == std::size_t(1 << D));
            REQUIRE(c.faces.size() == std::size_t(2 * D));
            REQUIRE(c.facets.size() == std::size_t(2 * D * (D - 1)));
            vec<D, double> centre = vec<D, double>::Zero();
            for (const int v : c.vertices)
                centre += p.col(v) / double(1 << D);
            for (std::size_t k = 0; k < c.facets.size(); ++k) {
                ++uses[std::size_t(c.facets[k])];
                flips[std::size_t(c.facets[k])] += c.flipped[k];
                const auto v = m.inward(c, k);
                Eigen::Matrix<double, D, D> q;
                for (int j = 0; j < D; ++j)
                    q.col(j) = p.col(v[std::size_t(j)]);
                CHECK(facet_normal<D, double>(q).dot(centre - q.col(0)) > 0.1);
            }
            CHECK(cell_volume(m, c, p) == doctest::Approx(h.determinant()).epsilon(1e-13));
        }
        for (std::size_t f = 0; f < m.facets.size(); ++f) {
            CHECK((uses[f] == 1 || uses[f] == 2));
            CHECK(flips[f] == uses[f] - 1);
        }
        CHECK(enclosed_volume(m, p) ==
              doctest::Approx(ipow(n, D) * h.determinant()).epsilon(1e-13));
    }
    // n = 1 is the single voxel in the numbering it had before tessellations (commit e9caeb9,
    // unit cube): facets (vertices, face), edges (a, b, diagonal_of), hinges, as stored in files.
    {
        const auto one = voxel_mesh<D, double>(mat<D, double>::Identity());
        std::vector<int> facets, edges, hinges;
        for (const auto& f : one.facets) {
            facets.insert(facets.end(), f.v.begin(), f.v.end());
            facets.push_back(f.face);
        }
        for (const auto& e : one.edges)
            edges.insert(edges.end(), {e.a, e.b, e.diagonal_of});
        for (const auto& g : one.hinges)
            hinges.insert(hinges.end(), {g.a, g.b, g.c, g.d});
        if constexpr (D == 2) {
            CHECK(facets == std::vector<int>{2, 0, 0, 1, 3, 1, 0, 1, 2, 3, 2, 3});
            CHECK(edges == std::vector<int>{2, 0, -1, 1, 3, -1, 0, 1, -1, 3, 2, -1});
            CHECK(hinges == std::vector<int>{2, 0, 1, -1, 0, 1, 3, -1, 1, 3, 2, -1, 3, 2, 0, -1});
        } else {
            CHECK(facets == std::vector<int>{0, 2, 6, 0, 0, 6, 4, 0, 1, 5, 7, 1, 1, 7, 3, 1,
                                             0, 4, 5, 2, 0, 5, 1, 2, 2, 3, 7, 3, 2, 7, 6, 3,
                                             0, 1, 3, 4, 0, 3, 2, 4, 4, 6, 7, 5, 4, 7, 5, 5});
            CHECK(edges == std::vector<int>{0, 6,  0,  1, 7,  1,  0,  5,  2,  2,  7,  3, 0,  3,
                                            4, 4,  7,  5, 0,  1,  -1, 0,  2,  -1, 0,  4, -1, 1,
                                            3, -1, 1,  5, -1, 2,  3,  -1, 2,  6,  -1, 3, 7,  -1,
                                            4, 5,  -1, 4, 6,  -1, 5,  7,  -1, 6,  7,  -1});
            CHECK(hinges == std::vector<int>{6, 0, 2, 4, 7, 1, 5, 3, 5, 0, 4, 1,
                                             7, 2, 3, 6, 3, 0, 1, 2, 7, 4, 6, 5});
        }
    }
    if constexpr (D == 3) {
        // The paper's counts (Sec. III B), the diagonals of the xy faces without springs.
        struct row {
            int n, vertices, edges, removed, triangles, interior;
        };
        for (const row r : {row{2, 27, 90, 12, 72, 1}, row{3, 64, 252, 36, 216, 8}}) {
            CAPTURE(r.n);
            const auto m = tessellation_mesh<3, double>(mat<3, double>::Identity(), r.n);
            const auto shape = wall_shape<3, double>::flex(m);
            const auto ext = exterior_vertices(m);
            CHECK(m.vertices() == r.vertices);
            CHECK(int(m.edges.size()) == r.edges);
            CHECK(int(std::count(shape.spring.begin(), shape.spring.end(), false)) == r.removed);
            CHECK(int(m.facets.size()) == r.triangles);
            CHECK(int(std::count(ext.begin(), ext.end(), false)) == r.interior);
        }
    }
    // Free vertices: the interior, and k exterior ones drawn by the seed.
    const auto m = tessellation_mesh<D, double>(h, 3);
    const auto ext = exterior_vertices(m);
    const auto mask = tessellation_free_mask(m, 6, 4);
    int free_ext = 0, free_int = 0;
    for (std::size_t v = 0; v < mask.size(); ++v)
        (ext[v] ? free_ext : free_int) += mask[v];
    CHECK(free_ext == 6);
    CHECK(free_int == ipow(2, D));
    CHECK(mask == tessellation_free_mask(m, 6, 4));
    CHECK(mask != tessellation_free_mask(m, 6, 5));
    CHECK_THROWS_AS(tessellation_free_mask(m, ipow(4, D), 1), std::invalid_argument);
    const auto empty = [&] { return tessellation_mesh<D, double>(h, 0); };
    CHECK_THROWS_AS(empty(), std::invalid_argument);
}

TEST_CASE_TEMPLATE("tessellation: a voxel's grains feel its own facets only, not the grains next "
                   "door",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // Two unit voxels side by side along x, one grain each, both overlapping the shared face
    // (x = 1) and each other: no pair energy; each is pushed back into its own voxel.
    std::vector<int> grains(std::size_t(ipow(2, D)), 0);
    grains[0] = grains[1] = 1;
    const auto w = fixed_walls<D>::tessellation(mat<D, double>::Identity(), 2, grains);
    fixed_scene<D> s(w, Eigen::VectorXd::Constant(2, 0.2));
    Eigen::VectorXd x(2 * D);
    x.setConstant(0.5);
    x[0] = 0.9;
    x[D] = 1.1;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
    const double upair =
        s.template visit_term<0>(x, [&](auto& t, const auto& v) { return t.energy(v); });
    CHECK(upair == 0.0);
    const double e = s.energy_gradient(x, g);
    const double facets = D - 1; // the face's triangles (per_triangle), one segment in 2D
    CHECK(e == doctest::Approx(2 * facets * harmonic{}.value(0.5)).epsilon(1e-14));
    CHECK(g[0] > 0); // dU/dx > 0: pushed towards -x, back into voxel 0
    CHECK(g[D] < 0);
    CHECK(std::abs(g[1]) <= 16 * std::numeric_limits<double>::epsilon() * std::abs(g[0]));
    CHECK_THROWS_AS(fixed_scene<D>(w, Eigen::VectorXd::Constant(3, 0.2)), std::invalid_argument);
    std::vector<int> negative = grains;
    negative[1] = -1;
    CHECK_THROWS_AS(fixed_walls<D>::tessellation(mat<D, double>::Identity(), 2, negative),
                    std::invalid_argument);
}

TEST_CASE_TEMPLATE("assignments of packings to the voxels of a tessellation", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto homogeneous = tessellation_assignment<D>(tessellation_pattern::homogeneous, 2, 3, 5);
    CHECK(homogeneous == std::vector<int>(std::size_t(ipow(2, D)), 3));
    // Layers along the last axis: the lower half first (n = 3: layers 0 and 1).
    for (const int n : {2, 3}) {
        const auto layers = tessellation_assignment<D>(tessellation_pattern::layers, n, 0, 1);
        REQUIRE(int(layers.size()) == ipow(n, D));
        for (int c = 0; c < ipow(n, D); ++c)
            CHECK(layers[std::size_t(c)] == (c / ipow(n, D - 1) >= n - n / 2 ? 1 : 0));
    }
}

TEST_CASE_TEMPLATE("homogeneous tessellation of a jammed voxel: its energy, forces and C; the "
                   "interior vertices free, linear response equals finite strain",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto [vox, xv] = jammed_voxel<fixed_scene<D>>(12, 1e-3, 1, triclinic<D>());
    const std::vector<voxel_packing<D>> library{voxel_packing_of(vox, xv)};
    const mat<D, double> h = library[0].h;
    Eigen::VectorXd gv(xv.size());
    const double uv = vox.energy_gradient(xv, gv);
    const auto lv = elastic::linear_response(vox, xv);
    REQUIRE(lv.ok);
    const int n = 2, cells = ipow(n, D);
    const auto assign = tessellation_assignment<D>(tessellation_pattern::homogeneous, n, 0, 0);
    SUBCASE("fixed walls: n^D copies of the voxel") {
        auto [s, x] = tessellate<fixed_scene<D>>(library, assign, n);
        Eigen::VectorXd g(x.size());
        CHECK(s.energy_gradient(x, g) == doctest::Approx(cells * uv).epsilon(1e-12));
        // (the copies' positions are rounded after the shift h c: forces agree to ~1e-14)
        CHECK((g - gv.replicate(cells, 1)).lpNorm<Eigen::Infinity>() < 1e-12);
        CHECK(s.boundary().volume() == doctest::Approx(cells * h.determinant()).epsilon(1e-13));
        CHECK(s.pressure(x) == doctest::Approx(vox.pressure(xv)).epsilon(1e-12));
        const auto lt = elastic::linear_response(s, x);
        REQUIRE(lt.ok);
        CHECK((lt.C_energy - lv.C_energy).norm() <= 1e-10 * lv.C_energy.norm());
        CHECK((lt.C_stress - lv.C_stress).norm() <= 1e-10 * lv.C_stress.norm());
        // One voxel: the voxel itself, its grains bit for bit.
        auto [one, x1] = tessellate<fixed_scene<D>>(library, {0}, 1);
        CHECK(x1 == xv);
        // (the same terms; the Verlet lists, built at other states, sum them in another order)
        CHECK(one.energy(x1) == doctest::Approx(vox.energy(xv)).epsilon(1e-14));
    }
    SUBCASE("flexible walls, interior vertices free: they stay at their sites, and C is the "
            "voxel's") {
        // An interior vertex is corner k of one voxel for every k, and every voxel holds the
        // same packing: the force on it is the sum of the forces of one voxel's grains on all
        // of that voxel's corners, zero at the voxel's force balance. Under an affine strain
        // every voxel strains alike and the springs and hinges about the vertex stay symmetric,
        // so it stays put and C_tess = C_vox exactly (not so for layers: next test).
        for (const int side : {2, 3}) {
            CAPTURE(side);
            const auto every =
                tessellation_assignment<D>(tessellation_pattern::homogeneous, side, 0, 0);
            auto [s, x] = tessellate<flexible_scene<D>>(library, every, side);
            const auto mask = tessellation_free_mask(s.boundary().mesh());
            Eigen::VectorXd y = s.set_free(x, mask);
            REQUIRE(s.free_vertices() == ipow(side - 1, D));
            Eigen::VectorXd g(y.size());
            s.energy_gradient(y, g);
            // (the voxel's residual forces, <= 1e-14 a grain)
            CHECK(g.tail(s.dof() - s.grain_dof()).template lpNorm<Eigen::Infinity>() < 1e-12);
            const Eigen::MatrixXd before = s.vertex_positions(y);
            // (to 1e-13: the copies' positions are rounded after the shift h c, and a voxel
            // relaxed to 1e-14 may have no representable copy within 1e-14 of balance: the 27
            // copies of seed 1's voxel stall at 1.09e-14)
            auto relax = newton();
            relax.force_tol = 1e-13;
            const auto rn = minimize::run(s, y, relax);
            CAPTURE(rn.diagnosis);
            REQUIRE(rn.converged());
            CHECK((s.vertex_positions(y) - before).template lpNorm<Eigen::Infinity>() < 1e-12);
            const auto lt = elastic::linear_response(s, y);
            REQUIRE(lt.ok);
            CHECK((lt.C_stress - lv.C_stress).norm() <= 1e-10 * lv.C_stress.norm());
            if (side == 2) {
                check_methods_agree(s, y, 1e-6, minimize::method::newton);
                check_energy_definition(s, y);
            }
        }
    }
}

TEST_CASE_TEMPLATE("layered tessellation of two voxels: held, C is their mean; the second scaled "
                   "onto the first's voxel keeps its overlaps, its C and p scale by f^-D",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto [v1, x1] = jammed_voxel<fixed_scene<D>>(12, 1e-3, 1, mat<D, double>::Identity());
    auto [v2, x2] = jammed_voxel<fixed_scene<D>>(12, 1e-3, 2, mat<D, double>::Identity());
    const std::vector<voxel_packing<D>> library{voxel_packing_of(v1, x1), voxel_packing_of(v2, x2)};
    const double f = library[0].h(0, 0) / library[1].h(0, 0);
    REQUIRE(std::abs(f - 1) > 1e-4); // two voxel sizes: the scaling is exercised
    const auto l1 = elastic::linear_response(v1, x1), l2 = elastic::linear_response(v2, x2);
    auto [s2, y2] = tessellate<fixed_scene<D>>({scaled_to(library[1], library[0].h)}, {0}, 1);
    const auto l2s = elastic::linear_response(s2, y2);
    REQUIRE((l1.ok && l2.ok && l2s.ok));
    const double fd = std::pow(f, -D);
    CHECK(s2.pressure(y2) == doctest::Approx(fd * v2.pressure(x2)).epsilon(1e-10));
    CHECK((l2s.C_energy - fd * l2.C_energy).norm() <= 1e-9 * l2s.C_energy.norm());
    CHECK(l2s.contacts == l2.contacts);
    const int n = 2;
    const auto assign = tessellation_assignment<D>(tessellation_pattern::layers, n, 0, 1);
    auto [s, x] = tessellate<fixed_scene<D>>(library, assign, n);
    const auto lt = elastic::linear_response(s, x);
    REQUIRE(lt.ok);
    for (const auto def : {elastic::definition::energy, elastic::definition::stress}) {
        const voigt_matrix<D, double> mean = (l1.C(def) + l2s.C(def)) / 2;
        CHECK((lt.C(def) - mean).norm() <= 1e-10 * mean.norm());
        elastic::measure_params<double> prm;
        prm.def = def;
        CHECK((tessellation_reference(library, assign, prm) - mean).norm() <= 1e-12 * mean.norm());
    }
    CHECK_THROWS_AS(tessellate<fixed_scene<D>>(library, {0, 1}, n), std::invalid_argument);
    CHECK_THROWS_AS(tessellate<fixed_scene<D>>(library, std::vector<int>(assign.size(), 2), n),
                    std::invalid_argument);
    voxel_packing<D> sheared = library[0]; // a voxel of another shape
    sheared.h = library[0].h(0, 0) * triclinic<D>();
    const std::vector<voxel_packing<D>> mixed{library[0], sheared};
    CHECK_THROWS_AS(tessellate<fixed_scene<D>>(mixed, assign, n), std::invalid_argument);
    // The interior vertex free: two packings push it off its site, C leaves the mean (the
    // paper's fluctuations about A((C1 + C2) / 2)), and both methods agree.
    auto [fs, fx] = tessellate<flexible_scene<D>>(library, assign, n);
    Eigen::VectorXd y = fs.set_free(fx, tessellation_free_mask(fs.boundary().mesh()));
    REQUIRE(minimize::run(fs, y, newton()).converged());
    const vec<D, double> site = library[0].h * vec<D, double>::Ones();
    CHECK((fs.vertex_positions(y).col(ipow(3, D) / 2) - site).norm() > 1e-9);
    const auto lf = elastic::linear_response(fs, y);
    const voigt_matrix<D, double> mean = (l1.C_stress + l2s.C_stress) / 2;
    CHECK((lf.C_stress - mean).norm() > 1e-6 * mean.norm());
    check_methods_agree(fs, y, 1e-6, minimize::method::newton);
    check_energy_definition(fs, y);
}

TEST_CASE_TEMPLATE("unjammed tessellations are detected: floppy walls, and empty voxels", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto [vox, xv] = jammed_voxel<fixed_scene<D>>(12, 1e-3, 1, mat<D, double>::Identity());
    const std::vector<voxel_packing<D>> library{voxel_packing_of(vox, xv)};
    const int n = 2;
    const auto assign = tessellation_assignment<D>(tessellation_pattern::homogeneous, n, 0, 0);
    elastic::measure_params<double> prm;
    auto measured = [&](flexible_scene<D>& s, Eigen::VectorXd& y) {
        REQUIRE(minimize::run(s, y, newton()).converged());
        return elastic::measure(s, y, prm);
    };
    auto [s, x] = tessellate<flexible_scene<D>>(library, assign, n);
    // Interior free: jammed.
    Eigen::VectorXd y = s.set_free(x, tessellation_free_mask(s.boundary().mesh()));
    const auto jammed = measured(s, y);
    CHECK_FALSE(unjammed(jammed).has_value());
    // Every vertex free: nothing holds the tessellation in place; it translates freely (D zero
    // modes beyond the rattlers'; the rotations are not zero modes here, as the freed exterior
    // vertices are not at force balance).
    y = s.set_free(y, std::vector<bool>(std::size_t(s.vertices()), true));
    const auto loose = elastic::measure(s, y, prm);
    const auto why = unjammed(loose);
    REQUIRE(why.has_value());
    CHECK(why->find("zero") != std::string::npos);
    // (a zero mode's pivot among negative ones may come out negative at round-off: seed 1's
    // voxel gives 2 zero and 4 negative pivots)
    CAPTURE(loose.linear.diagnosis);
    CHECK(loose.linear.zero_pivots + loose.linear.negative_pivots >= D);
    // Voxels with one small grain each, touching nothing: the walls alone carry no stress of the
    // grains, and C vanishes.
    voxel_packing<D> empty = library[0];
    empty.x = empty.h * Eigen::Matrix<double, D, 1>::Constant(0.5);
    empty.radius = Eigen::VectorXd::Constant(1, 0.01);
    auto [e, ex] = tessellate<flexible_scene<D>>({empty}, assign, n);
    Eigen::VectorXd ey = e.set_free(ex, tessellation_free_mask(e.boundary().mesh()));
    const auto hollow = measured(e, ey);
    const auto why_hollow = unjammed(hollow);
    REQUIRE(why_hollow.has_value());
    CHECK(why_hollow->find("C has an eigenvalue") != std::string::npos);
}

TEST_CASE_TEMPLATE("rattlers that touch: linear response takes them out of the packing, as finite "
                   "strain does, in a voxel and next to a free vertex",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // Seed 12: rattlers in both dimensions; in 3D one touches a grain (overlap 1e-15). Holding
    // it at its affine position, as linear response did before, tied that grain to it with a
    // full harmonic stiffness: C of the voxel was 17 % off finite strain, and in the
    // tessellation the interior vertex was stiffened too.
    auto [vox, xv] = jammed_voxel<fixed_scene<D>>(12, 1e-3, 12, mat<D, double>::Identity());
    const auto lv = elastic::linear_response(vox, xv);
    REQUIRE(lv.ok);
    REQUIRE(lv.rattlers > 0);
    check_methods_agree(vox, xv, 1e-6, minimize::method::newton);
    const std::vector<voxel_packing<D>> library{voxel_packing_of(vox, xv)};
    auto [s, x] = tessellate<flexible_scene<D>>(
        library, tessellation_assignment<D>(tessellation_pattern::homogeneous, 2, 0, 0), 2);
    Eigen::VectorXd y = s.set_free(x, tessellation_free_mask(s.boundary().mesh()));
    const auto lt = elastic::linear_response(s, y);
    REQUIRE(lt.ok);
    CHECK(lt.rattlers == ipow(2, D) * lv.rattlers);
    CHECK((lt.C_stress - lv.C_stress).norm() <= 1e-10 * lv.C_stress.norm());
    // (C^E is not the voxel's: it holds the walls' springs too, which the held exterior
    // stretches; it is the Hessian of the tessellation's relaxed total energy)
    check_energy_definition(s, y);
    check_methods_agree(s, y, 1e-6, minimize::method::newton);
}

TEST_CASE_TEMPLATE("tessellation: every energy term passes the generic checker, shared facets seen "
                   "from both sides",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // 2^D triclinic voxels of 4 grains each at random (overlapping walls, shared ones included,
    // and each other), every vertex free and moved at random: the flipped facets' grain-wall
    // elements, the voxel volumes and every shape term against finite differences.
    const int per = 4, cells = ipow(2, D);
    const auto r = bidisperse_radii<double>(per);
    const mat<D, double> h = cell_for_fraction<D, double>(r, D == 2 ? 0.8 : 0.6, triclinic<D>());
    flexible_scene<D> s(
        flexible_walls<D>::tessellation(h, 2, std::vector<int>(std::size_t(cells), per)),
        Eigen::VectorXd(r.replicate(cells, 1)));
    auto& shape = rest_shape(s);
    shape.volume = 1.3;
    shape.area = 0.7;
    shape.bending = 0.9;
    Eigen::VectorXd x(D * per * cells);
    for (int c = 0; c < cells; ++c) {
        const auto& cell = s.boundary().mesh().cells[std::size_t(c)];
        const vec<D, double> origin = s.boundary().mesh().vertex[std::size_t(cell.vertices[0])];
        const Eigen::VectorXd y = random_positions<D, double>(h, per, std::uint64_t(20 + c));
        for (int i = 0; i < per; ++i)
            x.segment<D>(D * (per * c + i)) = y.segment<D>(D * i) + origin;
    }
    x = perturb_vertices(s, x, 0.05, 9);
    REQUIRE(s.free_vertices() == s.vertices());
    const double tol = 2e-6;
    for (const std::size_t term : {0u, 1u, 2u}) {
        const test::term_errors e = term == 0   ? test::check_term<0>(s, x)
                                    : term == 1 ? test::check_term<1>(s, x)
                                                : test::check_term<2>(s, x);
        INFO("term " << term << ": gradient " << e.gradient << ", Hessian " << e.hessian
                     << ", strain gradient " << e.strain_gradient << ", strain Hessian "
                     << e.strain_hessian << ", mixed " << e.mixed);
        CHECK(e.all_nonzero());
        CHECK(e.worst() < tol);
    }
    // Grains overlap the shared facets from both sides (the flipped orientation is exercised).
    int shared_hits = 0;
    const auto uses = facet_uses(s.boundary().mesh());
    std::vector<contact<D, double>> contacts;
    s.template visit_term<1>(x, [&](auto& t, const auto& v) { t.add_contacts(v, contacts); });
    for (const auto& c : contacts)
        for (std::size_t f = 0; f < s.boundary().mesh().facets.size(); ++f)
            if (uses[f] == 2 && s.boundary().mesh().facets[f].face == c.face) {
                ++shared_hits;
                break;
            }
    CHECK(shared_hits >= 2);
}
