/// @file jamming.test.cpp  Jammed periodic packings in 2D and 3D: target pressure met, force
/// tolerance reached, isostatic contact counts at p = 1e-7, rattlers, determinism, the paper
/// and fast protocols, long double against double; the enthalpy objective and protocol.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include "granvox/analysis/contacts.hpp"
#include "granvox/minimize/fire.hpp"
#include "granvox/packing/enthalpy.hpp"
#include "granvox/packing/jamming.hpp"
#include "support/configs.hpp"
#include "support/jammed.hpp"

using namespace granvox;

namespace {

template <int D, class T = double>
test::jammed<D, T> make(int n, double p, std::uint64_t seed, jamming_protocol proto) {
    return test::make_jammed<D, T>(n, p, seed, proto);
}

} // namespace

TEST_CASE_TEMPLATE("jammed packings at p = 1e-7 meet the target and are isostatic", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    for (const auto proto : {jamming_protocol::paper, jamming_protocol::fast}) {
        int exactly_isostatic = 0;
        const std::uint64_t seeds = proto == jamming_protocol::paper ? 2 : 4; // paper: slow
        for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
            CAPTURE(seed);
            auto j = make<D>(32, 1e-7, seed, proto);
            REQUIRE(j.result.converged);
            const double p = j.scene.pressure(j.x);
            CHECK(std::abs(p - 1e-7) / 1e-7 < 1e-3);
            Eigen::VectorXd g(j.scene.dof());
            j.scene.energy_gradient(j.x, g);
            CHECK(g.cwiseAbs().maxCoeff() <= 1e-14);
            const auto net = analyse_contacts<D, double>(j.scene.contacts(j.x), 32);
            // Jammed: at least isostatic; at p N^2 ~ 1e-4 at most one extra contact.
            CHECK(net.n_contacts >= net.isostatic_count());
            CHECK(net.excess() <= 1);
            exactly_isostatic += net.excess() == 0;
            // Rattler invariants: every non-rattler keeps >= D + 1 contacts among non-rattlers.
            for (int g2 = 0; g2 < 32; ++g2)
                if (!net.rattler[std::size_t(g2)])
                    CHECK(net.count[std::size_t(g2)] >= D + 1);
        }
        CHECK(exactly_isostatic >= int(seeds) / 2);
    }
}

TEST_CASE_TEMPLATE("the same seed gives the same packing bit for bit", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto a = make<D>(24, 1e-4, 7, jamming_protocol::fast);
    auto b = make<D>(24, 1e-4, 7, jamming_protocol::fast);
    REQUIRE(a.result.converged);
    REQUIRE(b.result.converged);
    CHECK(a.x == b.x);
    CHECK(a.scene.boundary().cell() == b.scene.boundary().cell()); // growth compresses the cell
    CHECK(a.result.steps == b.result.steps);
    CHECK(a.result.minimizer_iterations == b.result.minimizer_iterations);
    auto c = make<D>(24, 1e-4, 8, jamming_protocol::fast);
    CHECK(a.x != c.x);
}

TEST_CASE_TEMPLATE("centre(): each grain's image nearest the origin, the same state", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    // A triclinic cell, grains placed over nine cells around the origin and beyond.
    mat<D, double> h = 7.5 * mat<D, double>::Identity();
    h(0, 1) = 2.0;
    const Eigen::VectorXd r = bidisperse_radii<double>(16);
    periodic_scene<D, harmonic, double> s(periodic<D, double>(h), r);
    Eigen::VectorXd x = random_positions<D, double>(mat<D, double>(3.0 * h), 16, 5);
    x.array() -= 1.5 * h(0, 0);
    Eigen::VectorXd y = x, gx(s.dof()), gy(s.dof());
    s.centre(y);
    const mat<D, double> inv = h.inverse();
    for (int k = 0; k < 16; ++k) {
        const vec<D, double> f = inv * y.segment<D>(D * k);
        CHECK(f.minCoeff() >= -0.5 - 1e-12);
        CHECK(f.maxCoeff() < 0.5 + 1e-12);
        // moved by a lattice vector
        const vec<D, double> n = inv * (x.segment<D>(D * k) - y.segment<D>(D * k));
        CHECK((n - n.array().round().matrix()).cwiseAbs().maxCoeff() < 1e-12);
    }
    CHECK(s.energy_gradient(y, gy) == doctest::Approx(s.energy_gradient(x, gx)).epsilon(1e-12));
    CHECK((gx - gy).cwiseAbs().maxCoeff() < 1e-12);
    const Eigen::VectorXd z = y;
    s.centre(y); // already centred: untouched, bit for bit
    CHECK(y == z);
}

TEST_CASE_TEMPLATE("jam() relaxes in centred coordinates: 1e-14 from a start far from the origin",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // The same start shifted by 4096 cell vectors along each axis: at |x| ~ 4096 L the spacing of
    // doubles is ~1e-11, so max force 1e-14 is out of reach unless jam() moves the grains to
    // their images near the origin first.
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = 1e-4;
    const auto r = bidisperse_radii<double>(16);
    const auto box = cube_for_fraction<D, double>(r, prm.phi_start);
    periodic_scene<D, harmonic, double> s(box, r);
    Eigen::VectorXd x = random_positions<D, double>(box, 16, 3);
    x.array() += 4096.0 * box.cell()(0, 0);
    const auto res = jam(s, x, prm);
    CAPTURE(res.diagnosis);
    REQUIRE(res.converged);
    Eigen::VectorXd g(s.dof());
    s.energy_gradient(x, g);
    CHECK(g.cwiseAbs().maxCoeff() <= 1e-14);
    CHECK(x.cwiseAbs().maxCoeff() <= 0.5 * s.boundary().cell()(0, 0) + 1.0);
    CHECK(res.longest_stagnation > 0);
    CHECK(res.minimizer_status == minimize::status::converged);
}

TEST_CASE_TEMPLATE("a force criterion below round-off: converged at the floor, which bounds what "
                   "one unit in the last place changes",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // 1e-18 lies far below what doubles resolve at |x| ~ 2 (spacing 4.4e-16): the first jammed
    // minimisation stalls, is accepted within roundoff_force(), and the rest stop at that floor.
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = 1e-4;
    prm.minimiser.force_tol = 1e-18;
    const auto r = bidisperse_radii<double>(16);
    const auto box = cube_for_fraction<D, double>(r, prm.fast_phi_start_3d);
    periodic_scene<D, harmonic, double> s(box, r);
    Eigen::VectorXd x = random_positions<D, double>(box, 16, 2);
    const auto res = jam(s, x, prm);
    CAPTURE(res.diagnosis);
    REQUIRE(res.converged);
    CHECK(std::abs(res.pressure - 1e-4) / 1e-4 < 1e-3);
    CHECK(res.force_floor > 1e-18);
    CHECK(res.force_floor < 1e-14);
    Eigen::VectorXd g(s.dof()), gp(s.dof());
    s.energy_gradient(x, g);
    CHECK(g.cwiseAbs().maxCoeff() <= res.force_floor);
    CHECK(g.cwiseAbs().maxCoeff() > 1e-18);
    // The floor against forces evaluated: moving every coordinate by one spacing of the largest
    // coordinate, with random signs, changes the forces by at most the floor (the linearised
    // bound; 1.5 times it for the rounding of the pair distances) and by more than a hundredth
    // of it (the bound is not idle).
    const double m = x.cwiseAbs().maxCoeff();
    const double ulp = std::nextafter(m, 2 * m) - m;
    std::mt19937_64 rng(5);
    double largest = 0;
    for (int k = 0; k < 20; ++k) {
        Eigen::VectorXd y = x;
        for (Eigen::Index i = 0; i < y.size(); ++i)
            y[i] += (rng() & 1) ? ulp : -ulp;
        s.energy_gradient(y, gp);
        const double change = (gp - g).cwiseAbs().maxCoeff();
        CHECK(change <= 1.5 * roundoff_force(s, x));
        largest = std::max(largest, change);
    }
    CHECK(largest > 0.01 * roundoff_force(s, x));
    // A reachable criterion never meets the floor: the default run reports none.
    prm.minimiser.force_tol = 1e-14;
    Eigen::VectorXd x2 = random_positions<D, double>(box, 16, 2);
    periodic_scene<D, harmonic, double> s2(box, r);
    const auto res2 = jam(s2, x2, prm);
    REQUIRE(res2.converged);
    CHECK(res2.force_floor == 0);
}

TEST_CASE_TEMPLATE("a higher target pressure gives a denser packing with more contacts", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto lo = make<D>(32, 1e-6, 3, jamming_protocol::fast);
    REQUIRE(lo.result.converged);
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = 1e-2;
    const double phi_lo = lo.scene.packing_fraction();
    const auto z_lo = analyse_contacts<D, double>(lo.scene.contacts(lo.x), 32).n_contacts;
    const auto r = jam(lo.scene, lo.x, prm);
    REQUIRE(r.converged);
    CHECK(std::abs(lo.scene.pressure(lo.x) - 1e-2) / 1e-2 < 1e-3);
    CHECK(lo.scene.packing_fraction() > phi_lo);
    CHECK(analyse_contacts<D, double>(lo.scene.contacts(lo.x), 32).n_contacts > z_lo);
}

TEST_CASE_TEMPLATE("the affine pressure slope against central differences; relaxation softens it",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    for (const double p : {1e-5, 1e-2}) {
        CAPTURE(p);
        auto j = make<D>(32, p, 6, jamming_protocol::fast);
        REQUIRE(j.result.converged);
        const double slope = affine_pressure_slope(j.scene, j.x);
        CHECK(slope == doctest::Approx(test::affine_slope_difference(j.scene, j.x)).epsilon(1e-5));
        // The relaxed slope, the bulk modulus: a small compression, relaxed, is below it.
        const double p0 = j.scene.pressure(j.x), dlnphi = 1e-3 * p0 / slope;
        j.scene.dilate(j.x, std::exp(-dlnphi / D));
        REQUIRE(minimize::run(j.scene, j.x, minimize::choice<double>{}).converged());
        const double relaxed = (j.scene.pressure(j.x) - p0) / dlnphi;
        CHECK(relaxed > 0);
        CHECK(relaxed < slope);
    }
}

TEST_CASE_TEMPLATE("fast protocol from a jammed state: a nearby pressure reached quasi-statically",
                   C, GRANVOX_DIMS) {
    // A sweep step: the Newton steps on p^(1/(alpha-1)) in ln phi (the affine slope, then the
    // secant) reach p_t from below or above in a few minimisations, without the growth step's
    // overshoot to p ~ 1e-3 and back, which rearranged the packing.
    constexpr int D = C::D;
    auto j = make<D>(32, 1e-6, 3, jamming_protocol::fast);
    REQUIRE(j.result.converged);
    for (const double pt : {1.5e-6, 1e-6}) { // compression, then decompression
        CAPTURE(pt);
        const double p0 = j.scene.pressure(j.x);
        std::vector<double> seen;
        auto record = [&](periodic_scene<D>& s, Eigen::VectorXd& x) {
            const auto r = minimize::run(s, x, minimize::choice<double>{});
            seen.push_back(s.pressure(x));
            return r;
        };
        jamming_params<double> prm;
        prm.protocol = jamming_protocol::fast;
        prm.target_pressure = pt;
        const auto r = jam(j.scene, j.x, prm, record);
        REQUIRE(r.converged);
        CHECK(std::abs(j.scene.pressure(j.x) - pt) / pt < 1e-3);
        CHECK(r.steps <= 4);
        for (const double p : seen) // every state between the start and just past the target
            CHECK((p - p0) / (pt - p0) < 1.2);
    }
}

TEST_CASE_TEMPLATE("fast protocol: a secant step that unjams the packing is not repeated", C,
                   GRANVOX_DIMS) {
    // 2D N = 32, seed 6, p_t = 1e-7: jammed at p = 1.5e-4 and 7.1e-5, the secant through them
    // lands below jamming (p ~ 1e-17); taking that secant again from there repeated the state
    // until the cap of 200 000 minimisations.
    constexpr int D = C::D;
    auto j = make<D>(32, 1e-7, 6, jamming_protocol::fast);
    CAPTURE(j.result.diagnosis);
    REQUIRE(j.result.converged);
    CHECK(j.result.steps < 1000);
    CHECK(std::abs(j.scene.pressure(j.x) - 1e-7) / 1e-7 < 1e-3);
}

TEST_CASE_TEMPLATE("long double relaxation agrees with double", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto j = make<D>(24, 1e-3, 5, jamming_protocol::fast);
    REQUIRE(j.result.converged);
    periodic_scene<D, harmonic, long double> sl(
        periodic<D, long double>(j.scene.boundary().cell().template cast<long double>()),
        j.scene.radius().template cast<long double>());
    Eigen::Matrix<long double, Eigen::Dynamic, 1> xl = j.x.template cast<long double>();
    minimize::fire2_params<long double> prm;
    prm.force_tol = 1e-17L;
    const auto r = minimize::fire2(sl, xl, prm);
    REQUIRE(r.converged());
    CHECK((xl.template cast<double>() - j.x).cwiseAbs().maxCoeff() < 1e-9);
    CHECK(std::abs(double(sl.pressure(xl)) - j.scene.pressure(j.x)) < 1e-9 * 1e-3);
}

TEST_CASE("bad protocol input is rejected") {
    CHECK_THROWS_AS(bidisperse_radii<double>(3), std::invalid_argument);
    CHECK_THROWS_AS(bidisperse_radii<double>(0), std::invalid_argument);
    CHECK_THROWS_AS(parse_jamming_protocol("slow"), std::invalid_argument);
    auto j = make<2>(8, 1e-3, 1, jamming_protocol::fast);
    jamming_params<double> prm;
    prm.target_pressure = -1;
    CHECK_THROWS_AS(jam(j.scene, j.x, prm), std::invalid_argument);
}

TEST_CASE_TEMPLATE("enthalpy: the dilation derivative and dH/dy against finite differences", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto j = make<D>(32, 1e-2, 3, jamming_protocol::fast);
    REQUIRE(j.result.converged);
    auto& s = j.scene;
    // dU/d ln(lambda) from the pair pass = tr(dU/dF) = -D V p, and U, g unchanged.
    Eigen::VectorXd g0(s.dof()), g1(s.dof());
    double w = 0;
    const double u0 = s.energy_gradient(j.x, g0);
    CHECK(s.energy_gradient_dilation(j.x, g1, w) == u0);
    CHECK(g1 == g0);
    CHECK(w == doctest::Approx(s.strain_gradient(j.x).trace()).epsilon(1e-12));
    CHECK(w == doctest::Approx(-D * s.volume() * s.pressure(j.x)).epsilon(1e-12));
    // H over (u, q) off balance and off the target: central differences along each component of
    // a few grains and the cell's q, and along a random direction.
    const double pt = 3e-2;
    enthalpy_objective<periodic_scene<D>> h(s, pt, 0.5);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> normal;
    Eigen::VectorXd y = h.state(j.x);
    for (Eigen::Index i = 0; i < y.size() - 1; ++i)
        y[i] += 1e-3 * normal(rng);
    y[y.size() - 1] = 0.02 * h.cell_length(); // lambda = exp(0.02)
    Eigen::VectorXd g(h.dof()), tmp(h.dof());
    const double h0 = h.energy_gradient(y, g);
    auto fd = [&](const Eigen::VectorXd& dir) {
        const double e = 1e-6;
        return (h.energy_gradient(y + e * dir, tmp) - h.energy_gradient(y - e * dir, tmp)) /
               (2 * e);
    };
    for (Eigen::Index i : {Eigen::Index(0), Eigen::Index(D + 1), y.size() - 1}) {
        CAPTURE(i);
        const Eigen::VectorXd dir = Eigen::VectorXd::Unit(y.size(), i);
        CHECK(fd(dir) == doctest::Approx(g[i]).epsilon(1e-6).scale(g.cwiseAbs().maxCoeff()));
    }
    Eigen::VectorXd dir(y.size());
    for (auto& v : dir)
        v = normal(rng);
    CHECK(fd(dir) == doctest::Approx(g.dot(dir)).epsilon(1e-6).scale(0));
    // The closed forms: dH/dq = D V (p_t - p) / s, and H = U + p_t V, at the state y.
    Eigen::VectorXd x;
    h.apply(y, x);
    CHECK(h0 == doctest::Approx(s.energy(x) + pt * s.volume()).epsilon(1e-13));
    CHECK(g[y.size() - 1] ==
          doctest::Approx(D * s.volume() * (pt - s.pressure(x)) / h.cell_length()).epsilon(1e-10));
    CHECK(h.scale(y) == doctest::Approx(std::exp(0.02)).epsilon(1e-15));
}

TEST_CASE_TEMPLATE("enthalpy relaxation: p = p_t, force balance, the cell's shape held", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto j = make<D>(32, 1e-3, 4, jamming_protocol::fast);
    REQUIRE(j.result.converged);
    const Eigen::Matrix<double, D, D> h0 = j.scene.boundary().cell();
    for (const double pt : {4e-3, 2e-4}) { // compression, then decompression
        CAPTURE(pt);
        const double v0 = j.scene.volume();
        const auto r =
            relax_enthalpy(j.scene, j.x, pt, minimize::relaxer(minimize::choice<double>{}));
        REQUIRE(r.converged());
        Eigen::VectorXd g(j.scene.dof());
        CHECK(r.energy == j.scene.energy_gradient(j.x, g));
        CHECK(g.cwiseAbs().maxCoeff() <= 1e-14);
        CHECK(r.max_force == g.cwiseAbs().maxCoeff());
        // Force balance of the cell: D V |p_t - p| / s <= 1e-14, far inside jam()'s 1e-3.
        CHECK(std::abs(j.scene.pressure(j.x) - pt) / pt < 1e-8);
        CHECK((pt > 1e-3) == (j.scene.volume() < v0));
        // The cell is a multiple of the first one.
        const Eigen::Matrix<double, D, D> h = j.scene.boundary().cell();
        const double f = h(0, 0) / h0(0, 0);
        CHECK((h - f * h0).cwiseAbs().maxCoeff() <= 1e-13 * h.cwiseAbs().maxCoeff());
    }
}

TEST_CASE_TEMPLATE("the enthalpy protocol: the target at 1e-3 and, below enthalpy_min_pressure, "
                   "at 1e-6; deterministic; periodic cells only",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    for (const double pt : {1e-3, 1e-6}) {
        CAPTURE(pt);
        auto a = make<D>(32, pt, 2, jamming_protocol::enthalpy);
        REQUIRE(a.result.converged);
        CHECK(std::abs(a.scene.pressure(a.x) - pt) / pt < 1e-3);
        Eigen::VectorXd g(a.scene.dof());
        a.scene.energy_gradient(a.x, g);
        CHECK(g.cwiseAbs().maxCoeff() <= 1e-14);
        CHECK(a.result.max_force == g.cwiseAbs().maxCoeff());
        CHECK(a.result.pressure == a.scene.pressure(a.x));
        CHECK(a.result.phi == a.scene.packing_fraction());
        // Quench, enthalpy; below 1e-4 the regula falsi's minimisations follow.
        if (pt >= 1e-4)
            CHECK(a.result.steps == 2);
        else
            CHECK(a.result.steps > 2);
        const auto net = analyse_contacts<D, double>(a.scene.contacts(a.x), 32);
        CHECK(net.n_contacts >= net.isostatic_count());
        auto b = make<D>(32, pt, 2, jamming_protocol::enthalpy);
        CHECK(a.x == b.x);
        CHECK(a.scene.boundary().cell() == b.scene.boundary().cell());
    }
    // Without the quench, from a jammed state (a sweep step): one enthalpy minimisation.
    auto j = make<D>(8, 1e-3, 1, jamming_protocol::fast);
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::enthalpy;
    prm.enthalpy_quench = false;
    prm.target_pressure = 3e-3;
    const double phi = j.scene.packing_fraction();
    const auto r = jam(j.scene, j.x, prm);
    REQUIRE(r.converged);
    CHECK(r.steps == 1);
    CHECK(j.scene.packing_fraction() > phi);
    CHECK(std::abs(j.scene.pressure(j.x) - 3e-3) / 3e-3 < 1e-8);
    // A minimiser callable only on the scene cannot minimise H: refused, not ignored.
    auto scene_only = [](periodic_scene<D>& s, Eigen::VectorXd& x) {
        return minimize::run(s, x, minimize::choice<double>{});
    };
    CHECK_THROWS_AS(jam(j.scene, j.x, prm, scene_only), std::invalid_argument);
}
