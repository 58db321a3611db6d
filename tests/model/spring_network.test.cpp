/// @file spring_network.test.cpp  The spring-network model (model/spring_network.hpp) and its
/// bond term (energy/bond_term.hpp): the term's derivatives by the generic checker, C of the
/// classic lattices against their closed forms (docs/ELASTIC.md, "Spring networks"), C^E of a
/// pre-stressed disordered network against second differences of relaxed energies, floppy
/// networks reported with their zero modes, free networks (open space that holds nothing) with
/// their rigid motions removed and C = 0, bad networks refused; a network's pressure control (the
/// dilation derivative, the enthalpy route) and the crystal networks of workflow/crystal_networks
/// (closed forms, supercell sizes, bond and stiffness rules, pressure, a floppy crystal).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "granvox/elastic/linear_response.hpp"
#include "granvox/minimize/fire.hpp"
#include "granvox/model/spring_network.hpp"
#include "granvox/packing/enthalpy.hpp"
#include "granvox/tensor/random.hpp"
#include "granvox/workflow/crystal_networks.hpp"
#include "support/configs.hpp"
#include "support/relaxed_energy.hpp"
#include "support/term_check.hpp"

using namespace granvox;

namespace {

/// A cubic (square) network with next-nearest springs, its nodes displaced by up to `jiggle` a
/// and every rest length scaled by `rest_scale` (so the bonds carry tension), in a sheared cell.
template <int D>
spring_network<D> disordered_network(int copies, double jiggle, double rest_scale,
                                     std::uint64_t seed) {
    auto net = cubic_network<D>(copies, 1.0, 1.0, 0.5);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-jiggle, jiggle);
    for (Eigen::Index k = 0; k < net.nodes.size(); ++k)
        net.nodes.data()[k] += u(rng);
    for (auto& b : net.bonds)
        b.rest *= rest_scale;
    mat<D, double> F = mat<D, double>::Identity();
    F(0, 1) = 0.1;
    net.cell.deform(F);
    net.nodes = F * net.nodes;
    return net;
}

template <int D>
double rel(const voigt_matrix<D>& a, const voigt_matrix<D>& b) {
    return (a - b).norm() / b.norm();
}

} // namespace

TEST_CASE_TEMPLATE("the bond term passes the generic term check", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto net = disordered_network<D>(3, 0.1, 0.9, 1);
    const auto s = net.scene();
    const auto err = test::check_term<0>(s, net.state());
    CHECK(err.all_nonzero());
    CHECK(err.worst() < 1e-7);
}

TEST_CASE("C of the simple cubic network with next-nearest springs: (k1 + 2 k2)/a, k2/a, k2/a") {
    const double a = 1.3, k1 = 1.0, k2 = 0.3;
    for (const int copies : {2, 3}) {
        const auto net = cubic_network<3>(copies, a, k1, k2);
        CHECK(net.bonds.size() == std::size_t(9 * copies * copies * copies)); // 3 + 6 a node
        auto s = net.scene();
        const auto lr = elastic::linear_response(s, net.state());
        REQUIRE(lr.ok);
        CHECK(lr.rattlers == 0);
        const auto expected = cubic_tensor<3, double>((k1 + 2 * k2) / a, k2 / a, k2 / a);
        CHECK(rel<3>(lr.C_energy, expected) < 1e-12);
        CHECK(rel<3>(lr.C_stress, expected) < 1e-12); // no pre-stress: the definitions agree
    }
}

TEST_CASE("C of the FCC nearest-neighbour network: 2k/a, k/a, k/a") {
    const double a = 1.1, k = 0.7;
    const auto net = fcc_network<double>(2, a, k);
    CHECK(net.size() == 32);
    CHECK(net.bonds.size() == std::size_t(6 * 32)); // 12 neighbours a node
    auto s = net.scene();
    const auto lr = elastic::linear_response(s, net.state());
    REQUIRE(lr.ok);
    CHECK(rel<3>(lr.C_energy, cubic_tensor<3, double>(2 * k / a, k / a, k / a)) < 1e-12);
}

TEST_CASE("C of the square network with diagonals (k1 + k2, k2, k2) and of the triangular "
          "network (isotropic, C11 = 3 C12 = 3 sqrt(3) k / 4, C66 = C12)") {
    const double a = 0.9, k1 = 1.0, k2 = 0.4, k = 0.8;
    auto sq = cubic_network<2>(4, a, k1, k2);
    auto ss = sq.scene();
    const auto lsq = elastic::linear_response(ss, sq.state());
    REQUIRE(lsq.ok);
    CHECK(rel<2>(lsq.C_energy, cubic_tensor<2, double>(k1 + k2, k2, k2)) < 1e-12);

    auto tri = triangular_network<double>(4, a, k);
    CHECK(tri.bonds.size() == std::size_t(3 * 16));
    auto st = tri.scene();
    const auto lt = elastic::linear_response(st, tri.state());
    REQUIRE(lt.ok);
    const double c12 = std::sqrt(3.0) / 4 * k;
    CHECK(rel<2>(lt.C_energy, cubic_tensor<2, double>(3 * c12, c12, c12)) < 1e-12);
    CHECK(rel<2>(lt.C_stress, cubic_tensor<2, double>(3 * c12, c12, c12)) < 1e-12);
}

TEST_CASE_TEMPLATE("C^E of a pre-stressed disordered network equals second differences of its "
                   "relaxed energy",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto net = disordered_network<D>(3, 0.15, 0.97, 2);
    auto s = net.scene();
    Eigen::VectorXd x = net.state();
    minimize::fire2_params<double> fp;
    fp.force_tol = 1e-13;
    REQUIRE(minimize::fire2(s, x, fp).converged());
    const auto lr = elastic::linear_response(s, x);
    REQUIRE(lr.ok);
    CHECK(lr.stress.norm() > 1e-3); // the bonds are stretched: C^S and C^E differ
    CHECK(rel<D>(lr.C_stress, lr.C_energy) > 1e-3);

    test::check_relaxed_energy_hessian(s, x, lr.C_energy, 1e-4, 1e-5, [&](auto& sc, auto& y) {
        return minimize::fire2(sc, y, fp).converged();
    });
}

TEST_CASE_TEMPLATE("a floppy network is reported with its zero modes, not as a modulus tensor", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    // Nearest neighbours only: each line of n nodes along an axis slides freely along it, one
    // zero mode per line and axis, n^(D-1) D in all, less the D translations removed.
    const int n = 3;
    const auto net = cubic_network<D>(n, 1.0, 1.0);
    auto s = net.scene();
    const auto lr = elastic::linear_response(s, net.state());
    CHECK_FALSE(lr.ok);
    const long lines = D * long(std::pow(n, D - 1));
    CHECK(lr.zero_pivots == lines - D);
    CHECK(lr.negative_pivots == 0);
    CHECK(lr.diagnosis.find("zero") != std::string::npos);
}

TEST_CASE_TEMPLATE("a free network is a free body: its rigid motions are removed, and its "
                   "modulus tensor is zero",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    constexpr int rigid = D * (D + 1) / 2;
    static_assert(spring_network_scene<D>::rigid_modes == D);
    static_assert(spring_network_scene<D, double, unbounded<D>>::rigid_modes == rigid);
    // A rigid block (next-nearest springs), jiggled and pre-stressed, so that every bond carries
    // force before it relaxes.
    auto net = free_cubic_network<D>(3, 1.0, 1.0, 0.5);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-0.15, 0.15);
    for (Eigen::Index k = 0; k < net.nodes.size(); ++k)
        net.nodes.data()[k] += u(rng);
    for (auto& b : net.bonds)
        b.rest *= 0.97;
    auto s = net.scene();
    Eigen::VectorXd x = net.state();
    const auto err = test::check_term<0>(s, x);
    CHECK(err.all_nonzero());
    CHECK(err.worst() < 1e-7);

    minimize::fire2_params<double> fp;
    fp.force_tol = 1e-13;
    REQUIRE(minimize::fire2(s, x, fp).converged());
    elastic::linear_response_params<double> prm;
    prm.hessian_eigenvalues = 4;
    const auto lr = elastic::linear_response(s, x, prm);
    // Without the rotations removed, the factorisation would meet D (D - 1) / 2 zero pivots.
    CAPTURE(lr.diagnosis);
    REQUIRE(lr.ok);
    CHECK(lr.zero_pivots == 0);
    CHECK(lr.free_dof == s.dof() - rigid);
    // W(F) = min_x U(F x) = min_y U(y) for a body that nothing holds: the relaxation undoes the
    // affine response exactly, and the balanced body has no stress.
    const double affine = lr.G2_affine.norm();
    CHECK(affine > 1.0);
    CHECK((lr.G2_affine - lr.G2_relaxation).norm() <= 1e-10 * affine);
    CHECK(lr.C_energy.norm() <= 1e-10 * affine / s.volume());
    CHECK(lr.stress.norm() <= 1e-11);
    CHECK(lr.C_stress.norm() <= 1e-10 * affine / s.volume());
    // The smallest non-trivial eigenvalues: the dense spectrum of H past its rigid zeros.
    const Eigen::MatrixXd H = Eigen::MatrixXd(s.hessian(x));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H, Eigen::EigenvaluesOnly);
    const double top = es.eigenvalues().cwiseAbs().maxCoeff();
    for (int k = 0; k < rigid; ++k)
        CHECK(std::abs(es.eigenvalues()[k]) <= 1e-10 * top);
    CHECK(es.eigenvalues()[rigid] > 1e-3 * top);
    REQUIRE(lr.hessian_eigenvalues.size() == 4);
    for (int k = 0; k < 4; ++k)
        CHECK(lr.hessian_eigenvalues[std::size_t(k)] ==
              doctest::Approx(es.eigenvalues()[rigid + k]).epsilon(1e-9));
}

TEST_CASE_TEMPLATE("a floppy free network is reported with its internal zero modes only", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    // Nearest neighbours only: n^D D coordinates against the bonds, which carry no state of
    // self-stress (no closed loop of a grid of squares can), so n^D D - bonds zero modes, of which
    // the D (D + 1) / 2 rigid motions are removed.
    const int n = 3;
    const auto net = free_cubic_network<D>(n, 1.0, 1.0, 0.0);
    auto s = net.scene();
    const auto lr = elastic::linear_response(s, net.state());
    CHECK_FALSE(lr.ok);
    CHECK(lr.zero_pivots == s.dof() - long(net.bonds.size()) - D * (D + 1) / 2);
    CHECK(lr.negative_pivots == 0);
    CHECK(lr.diagnosis.find("rigid motions") != std::string::npos);
}

TEST_CASE("bad networks are refused with a message") {
    auto net = cubic_network<2>(2, 1.0, 1.0);
    const Eigen::Vector2i none = Eigen::Vector2i::Zero();
    net.bonds.push_back({0, 9, none, 1.0, 1.0});
    CHECK_THROWS_WITH_AS(net.scene(), doctest::Contains("names node 9"), std::invalid_argument);
    net.bonds.back() = {0, 1, none, 1.0, -1.0};
    CHECK_THROWS_WITH_AS(net.scene(), doctest::Contains("stiffness"), std::invalid_argument);
    net.bonds.back() = {2, 2, none, 1.0, 1.0};
    CHECK_THROWS_WITH_AS(net.scene(), doctest::Contains("itself"), std::invalid_argument);
    net.bonds.back() = {0, 1, none, 1.0, 1.0};
    net.nodes.col(1) = net.nodes.col(0); // two nodes at one place: a bond without a direction
    CHECK_THROWS_WITH_AS(net.scene(), doctest::Contains("at its own place"), std::invalid_argument);
    net = cubic_network<2>(2, 1.0, 1.0);
    net.nodes(0, 0) = std::nan("");
    CHECK_THROWS_WITH_AS(net.scene(), doctest::Contains("finite"), std::invalid_argument);
    auto free = free_cubic_network<2>(2, 1.0, 1.0, 0.0);
    free.bonds.front().image = Eigen::Vector2i(1, 0);
    CHECK_THROWS_WITH_AS(free.scene(), doctest::Contains("open space has no images"),
                         std::invalid_argument);
}

TEST_CASE_TEMPLATE("dilate is a change of the unit of length for a network: rest lengths follow", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto net = disordered_network<D>(3, 0.1, 0.95, 4);
    auto s = net.scene();
    Eigen::VectorXd x = net.state();
    const double u = s.energy(x);
    const mat<D, double> sigma = s.stress(x);
    CHECK(u > 0);
    const double f = 1.7;
    s.dilate(x, f);
    // U = sum k/2 (l - l0)^2 scales as f^2, the stress -dU/dF / V as f^(2 - D).
    CHECK(s.energy(x) == doctest::Approx(f * f * u).epsilon(1e-13));
    CHECK((s.stress(x) - std::pow(f, 2 - D) * sigma).norm() <= 1e-13 * sigma.norm());
}

// --- pressure control of a network: the enthalpy route of packings (packing/enthalpy.hpp) ---

TEST_CASE_TEMPLATE("a network's dilation derivative is d U(lambda x, lambda H) / d ln lambda", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto net = disordered_network<D>(3, 0.1, 0.97, 6);
    auto s = net.scene();
    const Eigen::VectorXd x = net.state();
    Eigen::VectorXd g0(s.dof()), g1(s.dof());
    double w = 0;
    const double u0 = s.energy_gradient(x, g0);
    CHECK(s.energy_gradient_dilation(x, g1, w) == u0);
    CHECK(g1 == g0);
    CHECK(w == doctest::Approx(-D * s.volume() * s.pressure(x)).epsilon(1e-12));
    // central differences of U along the dilation, an independent route
    const mat<D, double> h = s.boundary().cell();
    const auto u_at = [&](double lambda) {
        auto t = net.scene();
        t.set_cell(mat<D, double>(lambda * h));
        return t.energy(Eigen::VectorXd(lambda * x));
    };
    const double e = 1e-5;
    const double fd = (u_at(std::exp(e)) - u_at(std::exp(-e))) / (2 * e);
    CHECK(w == doctest::Approx(fd).epsilon(1e-8));
}

TEST_CASE_TEMPLATE("relax_enthalpy brings a rigid network to the target pressure at force balance",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto net = disordered_network<D>(3, 0.1, 1.0, 7);
    for (auto& b : net.bonds) // rest lengths the present lengths: unstressed, p = 0 as built
        b.rest = (net.nodes.col(b.j) + net.cell.cell() * b.image.template cast<double>() -
                  net.nodes.col(b.i))
                     .norm();
    auto s = net.scene();
    Eigen::VectorXd x = net.state();
    CHECK(std::abs(s.pressure(x)) < 1e-14);
    minimize::choice<double> relax;
    for (const double pt : {1e-6, 1e-3}) {
        auto t = net.scene();
        Eigen::VectorXd y = net.state();
        const auto r = relax_enthalpy(t, y, pt, minimize::relaxer(relax));
        REQUIRE(r.converged());
        CHECK(r.max_force <= relax.force_tol);
        CHECK(t.pressure(y) == doctest::Approx(pt).epsilon(1e-6));
        CHECK(t.volume() < s.volume()); // compressed
    }
}

// --- crystal spring networks (workflow/crystal_networks.hpp; paper Appendix D) ---

namespace {

/// A cubic crystal of lattice constant a with the sites `frac` (3 x s) and, as neighbour lists,
/// every site within `shells` of the distances given (brute force over images -2..2, not the
/// library's route): the stand-in of a CrystalNN file entry.
io::crystal_structure test_crystal(double a, const Eigen::Matrix3Xd& frac,
                                   const std::vector<double>& shells) {
    io::crystal_structure c;
    c.material_id = "test";
    c.formula = "X";
    c.space_group = 225;
    c.lattice = a * Eigen::Matrix3d::Identity();
    c.frac = frac;
    c.species.assign(std::size_t(frac.cols()), "X");
    for (int i = 0; i < frac.cols(); ++i)
        for (int j = 0; j < frac.cols(); ++j)
            for (int n0 = -2; n0 <= 2; ++n0)
                for (int n1 = -2; n1 <= 2; ++n1)
                    for (int n2 = -2; n2 <= 2; ++n2) {
                        const Eigen::Vector3i n(n0, n1, n2);
                        const double l = (c.position(j, n) - c.position(i)).norm();
                        for (const double d : shells)
                            if (std::abs(l - d) < 1e-9 * d)
                                c.neighbours.push_back({i, j, n, 1.0});
                    }
    return c;
}

io::crystal_structure fcc_crystal(double a) {
    Eigen::Matrix3Xd f(3, 4);
    f << 0, 0.5, 0.5, 0, 0, 0.5, 0, 0.5, 0, 0, 0.5, 0.5;
    return test_crystal(a, f, {a / std::sqrt(2.0)});
}

voigt_matrix<3> cubic_tensor(double c11, double c12, double c44) {
    voigt_matrix<3> c = voigt_matrix<3>::Zero();
    c.topLeftCorner<3, 3>().setConstant(c12);
    c.topLeftCorner<3, 3>().diagonal().setConstant(c11);
    c.bottomRightCorner<3, 3>().diagonal().setConstant(c44);
    return c;
}

} // namespace

TEST_CASE("crystal network of an fcc crystal: the fcc closed form at every supercell size") {
    // 12 bonds a site of length r0 = a/sqrt 2, the unit; k = eps/r0^2 = 1; a = sqrt 2 in units
    // of r0: C11 = 2k/a, C12 = C44 = k/a (docs/ELASTIC.md), and no relaxation (a Bravais lattice)
    const auto c = fcc_crystal(3.7);
    const double a = std::sqrt(2.0);
    const voigt_matrix<3> closed = cubic_tensor(2 / a, 1 / a, 1 / a);
    for (const int copies : {1, 2, 3}) {
        CAPTURE(copies);
        workflow::crystal_network_params prm;
        prm.copies = copies;
        prm.pressures = {0};
        const auto r = workflow::measure_crystal_network(c, prm);
        CHECK(r.nodes == 4 * copies * copies * copies);
        CHECK(r.bonds == 24 * copies * copies * copies); // 4 sites x 12 / 2, per unit cell
        CHECK(r.unit_bonds == 24);
        CHECK(r.listed_one_way == 0);
        CHECK(r.length_unit == doctest::Approx(3.7 / std::sqrt(2.0)).epsilon(1e-14));
        REQUIRE(r.at.size() == 1);
        CHECK(r.at[0].response_ok);
        CHECK(rel<3>(r.at[0].C, closed) < 1e-12);
        CHECK(rel<3>(r.at[0].C_affine, closed) < 1e-12);
        CHECK(r.verdict() == "rigid");
    }
}

TEST_CASE("crystal network: the stiffness rules on two bond lengths, against closed forms") {
    // simple cubic, springs to the 6 nearest (a) and 12 next-nearest (a sqrt 2) neighbours:
    // C11 = (k1 + 2 k2)/a, C12 = C44 = k2/a. Unit of length: the mean of the unit cell's 3 + 6
    // bonds, <r0> = a (1 + 2 sqrt 2) / 3.
    const double a = 2.9;
    const auto c = test_crystal(a, Eigen::Matrix3Xd::Zero(3, 1), {a, a * std::sqrt(2.0)});
    const double unit = a * (1 + 2 * std::sqrt(2.0)) / 3, al = a / unit;
    workflow::crystal_network_params prm;
    prm.pressures = {0};
    prm.stiffness = workflow::spring_rule::potential; // k = 1 / r0^2
    auto r = workflow::measure_crystal_network(c, prm);
    CHECK(r.unit_bonds == 9);
    const double k1 = 1 / (al * al), k2 = 1 / (2 * al * al);
    CHECK(rel<3>(r.at[0].C, cubic_tensor((k1 + 2 * k2) / al, k2 / al, k2 / al)) < 1e-12);
    prm.stiffness = workflow::spring_rule::equal; // k = 1
    r = workflow::measure_crystal_network(c, prm);
    CHECK(rel<3>(r.at[0].C, cubic_tensor(3 / al, 1 / al, 1 / al)) < 1e-12);
}

TEST_CASE("crystal network: union and intersection of one-way neighbour lists") {
    auto c = fcc_crystal(3.0);
    const workflow::crystal_network_params prm;
    const auto both = workflow::crystal_spring_network(c, 2, prm.bonds, prm.stiffness);
    // site 0 lists site 1 once more, at a next-nearest image that site 1 does not list back
    c.neighbours.push_back({0, 1, Eigen::Vector3i(1, 0, 0), 0.5});
    const auto u = workflow::crystal_spring_network(c, 2, workflow::bond_rule::either,
                                                    workflow::spring_rule::potential);
    const auto i = workflow::crystal_spring_network(c, 2, workflow::bond_rule::both,
                                                    workflow::spring_rule::potential);
    CHECK(u.listed_one_way == 1);
    CHECK(u.unit_bonds == both.unit_bonds + 1);
    CHECK(u.network.bonds.size() == both.network.bonds.size() + 8);
    CHECK(i.unit_bonds == both.unit_bonds);
    CHECK(i.network.bonds.size() == both.network.bonds.size());
    // the same bond listed from both ends counts once
    c.neighbours.push_back({1, 0, Eigen::Vector3i(-1, 0, 0), 0.5});
    const auto twice = workflow::crystal_spring_network(c, 2, workflow::bond_rule::both,
                                                        workflow::spring_rule::potential);
    CHECK(twice.listed_one_way == 0);
    CHECK(twice.unit_bonds == both.unit_bonds + 1);
}

TEST_CASE("crystal network under pressure: the target reached; a floppy network buckles") {
    workflow::crystal_network_params prm;
    prm.pressures = {0, 1e-5, 1e-3};
    const auto r = workflow::measure_crystal_network(fcc_crystal(3.0), prm);
    REQUIRE(r.at.size() == 3);
    for (std::size_t q = 1; q < 3; ++q) {
        CHECK(r.at[q].relaxed);
        CHECK(r.at[q].pressure == doctest::Approx(prm.pressures[q]).epsilon(1e-6));
        CHECK(r.at[q].response_ok);
        // A_G moves with p by O(p) only (the bonds' tension term)
        CHECK(std::abs(r.at[q].report.a.A_G - r.at[0].report.a.A_G) < 10 * prm.pressures[q]);
    }
    CHECK(r.verdict() == "rigid");
    CHECK_FALSE(r.unstable_under_pressure());
    // simple cubic with nearest neighbours only: lines of nodes slide (zero modes), C44 = 0, and
    // compressed the sliding modes buckle (negative pivots)
    const auto sc = workflow::measure_crystal_network(
        test_crystal(2.0, Eigen::Matrix3Xd::Zero(3, 1), {2.0}), prm);
    CHECK(sc.at[0].zero_pivots > 0);
    CHECK_FALSE(sc.at[0].definite);
    CHECK(sc.at[2].negative_pivots > 0);
    CHECK(sc.verdict() == "floppy");
    CHECK(std::isnan(sc.at[0].C(0, 0))); // no C where linear response is not ok
    CHECK(std::isfinite(sc.at[0].C_affine(0, 0)));
    CHECK(sc.unstable_under_pressure());
    CHECK(sc.maxwell_excess == 3); // 3 bonds a node, 3 (8 - 1) coordinates: floppy by geometry
    prm.pressures = {-1};
    CHECK_THROWS_AS(workflow::measure_crystal_network(fcc_crystal(3.0), prm), parameter_error);
}

TEST_CASE("crystal network: the supercell of a crystal with two kinds of site and long bonds") {
    // rocksalt-like: sites 0 (0, 0, 0) and 1 (1/2, 0, 0), bonds 0-1 at distance a/2 and, to reach
    // images two cells away, every site to its own images at 2a along each axis. Each supercell
    // bond's rest length is its unit-cell bond's length over the length unit (an independent
    // route: the unit cell's geometry), and both ends of every bond are the sites it names.
    const double a = 2.5;
    Eigen::Matrix3Xd f(3, 2);
    f << 0, 0.5, 0, 0, 0, 0;
    auto c = test_crystal(a, f, {a / 2, 2 * a});
    for (const int copies : {1, 2, 3}) {
        CAPTURE(copies);
        const auto n = workflow::crystal_spring_network(c, copies, workflow::bond_rule::either,
                                                        workflow::spring_rule::potential);
        const long cells = long(copies) * copies * copies;
        CHECK(long(n.network.size()) == 2 * cells);
        CHECK(long(n.network.bonds.size()) == n.unit_bonds * cells);
        for (const auto& b : n.network.bonds) {
            const vec<3, double> r = n.network.nodes.col(b.j) +
                                     n.network.cell.cell() * b.image.cast<double>() -
                                     n.network.nodes.col(b.i);
            CHECK(r.norm() == doctest::Approx(b.rest).epsilon(1e-14));
            const double l = b.rest * n.length_unit; // Angstrom
            const bool cross = b.i % 2 != b.j % 2;
            CHECK(l == doctest::Approx(cross ? a / 2 : 2 * a).epsilon(1e-12));
            CHECK(b.stiffness == doctest::Approx(1 / (b.rest * b.rest)).epsilon(1e-14));
        }
    }
}

TEST_CASE("crystal network: a one-way list entry to a site's own image, and a crystal without a "
          "network") {
    auto c = fcc_crystal(3.0);
    const auto base = workflow::crystal_spring_network(c, 2, workflow::bond_rule::both,
                                                       workflow::spring_rule::potential);
    c.neighbours.push_back({2, 2, Eigen::Vector3i(0, 1, 0), 0.3}); // +n listed, -n not
    const auto u = workflow::crystal_spring_network(c, 2, workflow::bond_rule::either,
                                                    workflow::spring_rule::potential);
    const auto i = workflow::crystal_spring_network(c, 2, workflow::bond_rule::both,
                                                    workflow::spring_rule::potential);
    CHECK(u.listed_one_way == 1);
    CHECK(u.unit_bonds == base.unit_bonds + 1);
    CHECK(i.unit_bonds == base.unit_bonds);
    c.neighbours.push_back({2, 2, Eigen::Vector3i(0, -1, 0), 0.3}); // now both: one bond
    const auto both = workflow::crystal_spring_network(c, 2, workflow::bond_rule::both,
                                                       workflow::spring_rule::potential);
    CHECK(both.listed_one_way == 0);
    CHECK(both.unit_bonds == base.unit_bonds + 1);
    // no bonds: the row is "failed" with the reason, the run goes on
    c.neighbours.clear();
    const auto r = workflow::measure_crystal_network(c, workflow::crystal_network_params{});
    CHECK(r.verdict() == "failed");
    CHECK(r.error.find("no bonds") != std::string::npos);
    CHECK(r.at.empty());
}

TEST_CASE("crystal_networks_report: the summary is the mean of its rows") {
    // two crystals in a file: fcc (rigid) and simple cubic with nearest neighbours (floppy)
    const auto entry = [](const io::crystal_structure& c, const std::string& id) {
        nlohmann::json nb = nlohmann::json::array();
        for (const auto& n : c.neighbours)
            nb.push_back({n.i, n.j, n.image[0], n.image[1], n.image[2], n.weight});
        nlohmann::json frac = nlohmann::json::array(), lattice = nlohmann::json::array();
        for (Eigen::Index k = 0; k < c.frac.cols(); ++k)
            frac.push_back({c.frac(0, k), c.frac(1, k), c.frac(2, k)});
        for (int r = 0; r < 3; ++r)
            lattice.push_back({c.lattice(0, r), c.lattice(1, r), c.lattice(2, r)});
        return nlohmann::json{{"material_id", id},  {"formula", "X"},       {"space_group", 225},
                              {"lattice", lattice}, {"species", c.species}, {"frac", frac},
                              {"neighbours", nb}};
    };
    const std::string path = "crystal_networks_report_test.json";
    {
        std::ofstream out(path);
        out << nlohmann::json{{"crystals",
                               {entry(fcc_crystal(3.0), "fcc"),
                                entry(test_crystal(2.0, Eigen::Matrix3Xd::Zero(3, 1), {2.0}), "sc"),
                                entry(fcc_crystal(4.0), "fcc2")}}}
                   .dump();
    }
    workflow::crystal_networks_setup setup;
    setup.structures = path;
    setup.prm.pressures = {0, 1e-4};
    const auto j = workflow::crystal_networks_report(setup);
    std::remove(path.c_str());
    REQUIRE(j["networks"].size() == 3);
    const auto& sum = j["summary"];
    CHECK(sum["verdicts"]["rigid"] == 2);
    CHECK(sum["verdicts"]["floppy"] == 1);
    CHECK(sum["floppy_by_geometry"] == 1); // 3 bonds a node: Maxwell's count is not short
    CHECK(sum["floppy_by_counting"] == 0);
    CHECK(sum["unstable_under_pressure"] == 1);
    // the rigid subset's mean at each pressure is the mean of the two fcc rows
    for (int q = 0; q < 2; ++q) {
        const double a0 = j["networks"][0]["at"][q]["relaxed_moduli"]["A_G"];
        const double a2 = j["networks"][2]["at"][q]["relaxed_moduli"]["A_G"];
        const auto& m = sum["subsets"]["rigid"]["networks"][q]["A_G"];
        CHECK(m["count"] == 2);
        CHECK(m["mean"].get<double>() == doctest::Approx((a0 + a2) / 2).epsilon(1e-14));
    }
    CHECK(sum["subsets"]["measured"]["networks"][0]["A_G"]["count"] == 2); // sc has no C
    CHECK(j["networks"][1]["at"][0]["relaxed_moduli"]["A_G"].is_null());
}
