/// @file rearrangements.test.cpp  Contact changes (packing/rearrangements.hpp): the contact keys
/// and their comparison by hand; a grain in a rectangular voxel whose first new contact, under
/// compression and under simple shear, is known in closed form; and on jammed packings (periodic
/// and in fixed walls, 2D and 3D) that a change is found and does not move when the overlap
/// threshold changes by decades.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "granvox/packing/rearrangements.hpp"
#include "granvox/packing/voxel_start.hpp"
#include "granvox/scene/periodic_scene.hpp"
#include "granvox/scene/walled_scene.hpp"
#include "support/configs.hpp"

using namespace granvox;

TEST_CASE_TEMPLATE("contact keys: pairs ordered, images and walls kept apart, the threshold", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    using ct = contact<D, double>;
    using img = Eigen::Matrix<int, D, 1>;
    const img e = img::Unit(0), zero = img::Zero();
    const vec<D, double> r = vec<D, double>::Zero();
    // The same pair seen from either grain, with its image, is one key; its other image, a
    // grain's own image in either direction, a wall face and a near miss are each their own.
    const std::vector<ct> a{{2, 1, e, r, 1e-7},        {1, 2, -e, r, 1e-7},
                            {1, 2, e, r, 1e-7},        {3, 3, e, r, 1e-7},
                            {3, 3, -e, r, 1e-7},       {4, -1, zero, r, 1e-7, 2},
                            {4, -1, zero, r, 1e-7, 3}, {0, 1, zero, r, 1e-13}};
    const auto keys = contact_keys(a, 1e-12);
    CHECK(keys.size() == 5);
    CHECK(keys[0][0] == 1);
    CHECK(keys[0][1] == 2);
    CHECK(contact_keys(a, 1e-14).size() == 6); // the near miss counts below its overlap
    CHECK(contact_keys(a, 1e-6).empty());
    // One pair broken, one wall contact broken, one made.
    const std::vector<ct> b{
        {1, 2, -e, r, 1e-7}, {3, 3, e, r, 1e-7}, {4, -1, zero, r, 1e-7, 2}, {0, 1, zero, r, 1e-9}};
    const auto ch = compare_contacts<D>(keys, contact_keys(b, 1e-12));
    CHECK(ch.broken.size() == 2);
    CHECK(ch.broken_walls == 1);
    CHECK(ch.made.size() == 1);
    CHECK(ch.made_walls == 0);
    CHECK(ch.made[0][0] == 0);
    CHECK(ch.count() == 3);
    CHECK_FALSE(compare_contacts<D>(keys, keys).any());
}

TEST_CASE_TEMPLATE("a grain in a rectangular voxel: its first new contact under compression and "
                   "under shear, in closed form",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // Radius 1/2 at the centre of a voxel a x b (x a in 3D), a = 0.9 < 1 < b = 1.02: it presses
    // on the faces normal to x (and z) and clears those normal to y by (b - 1) / 2.
    const double a = 0.9, b = 1.02, radius = 0.5;
    mat<D, double> h = mat<D, double>::Identity() * a;
    h(1, 1) = b;
    const Eigen::VectorXd rad = Eigen::VectorXd::Constant(1, radius);
    fixed_scene<D> s(fixed_walls<D>::voxel(h), rad);
    const Eigen::VectorXd x = h.rowwise().sum() / 2; // the centre: in balance by symmetry
    rearrangement_params<double> prm;

    SUBCASE("shear: the y faces tilt and meet the grain at gamma* = sqrt((b / 2r)^2 - 1)") {
        // y -> y + gamma x (Voigt xy) keeps the x (and z) faces and tilts the y faces to a
        // distance (b / 2) / sqrt(1 + gamma^2) from the centre, which the grain keeps.
        const double star = std::sqrt(b * b / (4 * radius * radius) - 1);
        prm.gamma_start = 1e-3;
        prm.precision = 1e-6;
        const auto r = shear_test(s, x, prm);
        REQUIRE_MESSAGE(r.ok, r.diagnosis);
        REQUIRE(r.changed);
        CHECK(r.shear == voigt_size<D> - 1);
        CHECK(r.lower < star);
        CHECK(r.gamma_b >= star);
        CHECK(r.gamma_b - r.lower <= prm.precision * r.gamma_b);
        CHECK(r.changes.made.size() == 2); // both y faces at once
        CHECK(r.changes.made_walls == 2);
        CHECK(r.changes.broken.empty());
        CHECK_FALSE(r.hold_pressure);
        // The pressure held: it comes from the x (and z) faces, which simple shear leaves where
        // they are, so the protocol has nothing to do and meets the same gamma*.
        prm.hold_pressure = true;
        const auto held = shear_test(s, x, prm);
        REQUIRE_MESSAGE(held.ok, held.diagnosis);
        REQUIRE(held.changed);
        CHECK(held.hold_pressure);
        CHECK(held.lower < star);
        CHECK(held.gamma_b >= star);
        CHECK(held.pressure_b == doctest::Approx(s.pressure(x)).epsilon(prm.pressure_tolerance));
        CHECK(held.changes.made == r.changes.made);
        prm.hold_pressure = false;
        // Not sheared far enough: no change, and the last strain tried is gamma_max.
        prm.gamma_max = 0.9 * star;
        const auto none = shear_test(s, x, prm);
        CHECK(none.ok);
        CHECK_FALSE(none.changed);
        CHECK(none.lower == doctest::Approx(prm.gamma_max));
    }
    SUBCASE("compression: the y faces meet the grain at the dilation f* = 2r / b") {
        // The pressure there, from the scene at that hand-placed state: the first increment
        // dp_k with p0 + dp_k above it is dp_b.
        fixed_scene<D> star_scene = s;
        Eigen::VectorXd xs = x;
        star_scene.dilate(xs, 2 * radius / b);
        const double p0 = s.pressure(x), pstar = star_scene.pressure(xs);
        REQUIRE(pstar > p0);
        prm.dp_min = 1e-4 * p0;
        prm.dp_max = p0;
        prm.increments = 60;
        prm.pressure_tolerance = 1e-6; // of dp: far inside the margin below
        int expected = -1;
        for (int k = 0; k < prm.increments && expected < 0; ++k) {
            const double dp =
                prm.dp_min * std::pow(prm.dp_max / prm.dp_min, k / double(prm.increments - 1));
            REQUIRE(std::abs(p0 + dp - pstar) > 1e-5 * pstar); // no target at the edge
            if (p0 + dp > pstar)
                expected = k;
        }
        REQUIRE(expected > 0);
        const auto r = compression_test(s, x, prm);
        REQUIRE_MESSAGE(r.ok, r.diagnosis);
        REQUIRE(r.changed);
        CHECK(r.increment == expected);
        CHECK(r.pressure == doctest::Approx(p0).epsilon(1e-14));
        CHECK(r.pressure_reached > pstar);
        CHECK(r.dp_last_unchanged < pstar - p0);
        CHECK(r.changes.made.size() == 2);
        CHECK(r.changes.made_walls == 2);
        CHECK(r.changes.broken.empty());
    }
}

namespace {

/// A packing of n grains jammed at pressure p (fast protocol, damped Newton).
template <class Scene>
std::pair<Scene, Eigen::VectorXd> jammed(Scene s, Eigen::VectorXd x, double p) {
    jamming_params<double> jp;
    jp.protocol = jamming_protocol::fast;
    jp.minimiser.which = minimize::method::newton;
    jp.target_pressure = p;
    const auto r = jam(s, x, jp);
    REQUIRE_MESSAGE(r.converged, r.diagnosis);
    return {std::move(s), std::move(x)};
}

/// Both tests on a jammed packing (the shear at fixed volume and at fixed pressure): a change is
/// found within the bracket precision, the held pressure is p_0 within its tolerance, and
/// thresholds 1e-13 and 1e-10 give the same increment, the same strain within the precision, and
/// the same contacts made and broken.
template <class Scene>
void check_jammed(const Scene& s, const Eigen::VectorXd& x) {
    rearrangement_params<double> prm;
    prm.dp_min = 1e-6;
    prm.dp_max = 1e-1;
    prm.increments = 15;
    prm.gamma_start = 1e-6;
    prm.precision = 1e-3;
    std::vector<compression_result<Scene::dim, double>> comp;
    std::vector<shear_result<Scene::dim, double>> shear, held;
    Scene s0 = s;
    const double p0 = s0.pressure(x);
    for (const double threshold : {1e-13, 1e-10}) {
        prm.threshold = threshold;
        comp.push_back(compression_test(s, x, prm));
        shear.push_back(shear_test(s, x, prm));
        prm.hold_pressure = true;
        held.push_back(shear_test(s, x, prm));
        prm.hold_pressure = false;
        CAPTURE(threshold);
        REQUIRE_MESSAGE(held.back().ok, held.back().diagnosis);
        REQUIRE(held.back().changed);
        CHECK(std::abs(held.back().pressure_b - p0) <= prm.pressure_tolerance * p0);
        REQUIRE_MESSAGE(comp.back().ok, comp.back().diagnosis);
        REQUIRE_MESSAGE(shear.back().ok, shear.back().diagnosis);
        REQUIRE(comp.back().changed);
        REQUIRE(shear.back().changed);
        CHECK(shear.back().gamma_b - shear.back().lower <= 1e-3 * shear.back().gamma_b);
    }
    for (std::size_t k = 1; k < comp.size(); ++k) {
        CHECK(comp[k].increment == comp[0].increment);
        CHECK(comp[k].changes.made == comp[0].changes.made);
        CHECK(comp[k].changes.broken == comp[0].changes.broken);
        // (a contact being made grows from zero overlap: the threshold moves where the bisection
        // sees it by far less than the precision)
        CHECK(std::abs(shear[k].gamma_b - shear[0].gamma_b) <= 2e-3 * shear[0].gamma_b);
        CHECK(shear[k].changes.made == shear[0].changes.made);
        CHECK(shear[k].changes.broken == shear[0].changes.broken);
        CHECK(std::abs(held[k].gamma_b - held[0].gamma_b) <= 2e-3 * held[0].gamma_b);
        // At fixed pressure a grain can unload continuously: its contacts' overlaps all go to
        // zero together as gamma -> gamma_b (3D fixed walls, seed 3: grain 7's four). The larger
        // threshold sees the first of them go a little earlier, the smaller one all of them:
        // the same event at the same strain, one set of changes inside the other.
        auto nested = [](const auto& a, const auto& b) {
            return std::includes(a.begin(), a.end(), b.begin(), b.end()) ||
                   std::includes(b.begin(), b.end(), a.begin(), a.end());
        };
        CHECK(nested(held[k].changes.made, held[0].changes.made));
        CHECK(nested(held[k].changes.broken, held[0].changes.broken));
        CHECK(held[k].changes.count() + held[0].changes.count() > 0);
    }
}

} // namespace

TEST_CASE_TEMPLATE("jammed packings, periodic and in fixed walls: a change is found, "
                   "independent of the threshold",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const int n = 12;
    const auto radius = bidisperse_radii<double>(n);
    SUBCASE("periodic") {
        const auto box = cube_for_fraction<D, double>(radius, 0.3);
        auto [s, x] = jammed(periodic_scene<D, harmonic, double>(box, radius),
                             random_positions<D, double>(box, n, 3), 1e-3);
        check_jammed(s, x);
    }
    SUBCASE("fixed cubic walls") {
        auto [s0, x0] = voxel_start<fixed_scene<D>>(radius, 0.3, mat<D, double>::Identity(), 3);
        auto [s, x] = jammed(s0, x0, 1e-3);
        check_jammed(s, x);
    }
}
