/// @file jamming.test.cpp  Jammed periodic packings in 2D and 3D: target pressure met, force
/// tolerance reached, isostatic contact counts at p = 1e-7, rattlers, determinism, both
/// protocols, long double against double.
#include <doctest/doctest.h>

#include "granvox/minimize/fire.hpp"
#include "granvox/packing/contacts.hpp"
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
