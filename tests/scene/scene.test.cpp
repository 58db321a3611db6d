/// @file scene.test.cpp  The scene (basic_scene.hpp, scene.hpp, periodic_scene.hpp): a scene
/// built from term values against the packing scene, the term concept (energy/term.hpp), the
/// state layout and accessors, and the periodic pair energy against independent routes: finite
/// differences (gradient, Hessian, virial), brute-force image sums, and the pair list against brute
/// force; in 2D and 3D, double and long double.
#include <doctest/doctest.h>

#include <random>
#include <set>
#include <tuple>

#include "granvox/scene/periodic_scene.hpp"
#include "granvox/scene/walled_scene.hpp"
#include "support/configs.hpp"

using namespace granvox;
using granvox::test::close;

namespace {

/// A random bidisperse configuration (radii 0.5, 0.7) at packing fraction phi in a cell with
/// the given shape (columns scaled to the right volume).
template <int D, class T, class Potential = harmonic>
std::pair<periodic_scene<D, Potential, T>, Eigen::Matrix<T, Eigen::Dynamic, 1>>
random_scene(int n, double phi, std::uint64_t seed, mat<D, T> shape = mat<D, T>::Identity(),
             Potential pot = {}, neighbour_method method = neighbour_method::automatic) {
    Eigen::Matrix<T, Eigen::Dynamic, 1> r(n);
    T vol = 0;
    for (int k = 0; k < n; ++k) {
        r[k] = k < n / 2 ? T(0.5) : T(0.7);
        vol += ball_volume<D, T>(r[k]);
    }
    using std::pow;
    const T scale = pow(vol / T(phi) / shape.determinant(), T(1) / T(D));
    periodic<D, T> box(mat<D, T>(scale * shape));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::Matrix<T, Eigen::Dynamic, 1> x(D * n);
    for (int k = 0; k < n; ++k) {
        vec<D, T> s;
        for (int a = 0; a < D; ++a)
            s[a] = T(u(rng)) * T(1.2) - T(0.1); // some grains outside the cell: unwrapped input
        x.template segment<D>(D * k) = box.cell() * s;
    }
    return {periodic_scene<D, Potential, T>(box, r, pot, T(0.3), method), x};
}

} // namespace

TEST_CASE_TEMPLATE("gradient and Hessian match finite differences", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    auto check = [](auto scene, Eigen::VectorXd x) {
        Eigen::VectorXd g(scene.dof()), gp(scene.dof()), gm(scene.dof());
        scene.energy_gradient(x, g);
        const auto H = Eigen::MatrixXd(scene.hessian(x));
        CHECK(scene.contacts(x).size() > 5);
        const double h = 1e-6;
        double gerr = 0, herr = 0;
        for (Eigen::Index k = 0; k < x.size(); ++k) {
            Eigen::VectorXd xp = x, xm = x;
            xp[k] += h;
            xm[k] -= h;
            gerr = std::max(gerr, std::abs((scene.energy(xp) - scene.energy(xm)) / (2 * h) - g[k]));
            scene.energy_gradient(xp, gp);
            scene.energy_gradient(xm, gm);
            herr = std::max(herr, ((gp - gm) / (2 * h) - H.col(k)).cwiseAbs().maxCoeff());
        }
        CHECK(gerr < 1e-7);
        CHECK(herr < 1e-6);
        CHECK((H - H.transpose()).norm() <= 1e-14 * H.norm());
    };
    auto [s1, x1] = random_scene<D, T>(40, D == 2 ? 0.9 : 0.7, 1);
    check(s1, x1);
    auto [s2, x2] =
        random_scene<D, T, hertzian>(40, D == 2 ? 0.9 : 0.7, 2, test::skewed_shape<D, T>());
    check(s2, x2);
    auto [s3, x3] = random_scene<D, T, power_law>(30, D == 2 ? 0.9 : 0.7, 3,
                                                  test::skewed_shape<D, T>(), {1.0, 2.7});
    check(s3, x3);
}

TEST_CASE_TEMPLATE("virial stress is minus the strain derivative of U over V", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    auto [scene, x] = random_scene<D, T>(50, D == 2 ? 0.88 : 0.68, 4, test::skewed_shape<D, T>());
    const mat<D, T> sigma = scene.stress(x);
    CHECK(scene.pressure(x) > 0); // compressed: positive pressure
    const double h = 1e-6;
    for (int a = 0; a < D; ++a)
        for (int b = a; b < D; ++b) {
            mat<D, T> E = mat<D, T>::Zero();
            E(a, b) = E(b, a) = 1;
            auto sp = scene;
            auto sm = scene;
            Eigen::VectorXd xp = x, xm = x;
            sp.deform(xp, mat<D, T>(mat<D, T>::Identity() + h * E));
            sm.deform(xm, mat<D, T>(mat<D, T>::Identity() - h * E));
            const double dU = (sp.energy(xp) - sm.energy(xm)) / (2 * h);
            const double expected = -scene.boundary().volume() * (sigma.cwiseProduct(E)).sum();
            CHECK(close(dU, expected, 1e-7, 1e-3));
        }
}

TEST_CASE_TEMPLATE("energy is invariant under translation and periodic wrapping", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    auto [scene, x] = random_scene<D, T>(60, D == 2 ? 0.9 : 0.7, 5, test::skewed_shape<D, T>());
    Eigen::VectorXd g(scene.dof());
    const double u0 = scene.energy_gradient(x, g);
    Eigen::VectorXd net = Eigen::VectorXd::Zero(D);
    for (int k = 0; k < 60; ++k)
        net += g.template segment<D>(D * k);
    // Newton's third law: zero to the round-off of summing the pair forces.
    CHECK(net.norm() <= 64 * std::numeric_limits<double>::epsilon() * g.cwiseAbs().sum());
    CHECK(g.norm() > 0);
    Eigen::VectorXd y = x;
    vec<D, T> c = vec<D, T>::Constant(T(0.37));
    for (int k = 0; k < 60; ++k) // a translation plus lattice jumps of every second grain
        y.template segment<D>(D * k) +=
            c + (k % 2 ? vec<D, T>(scene.boundary().cell().col(0)) : vec<D, T>::Zero());
    CHECK(close(scene.energy(y), u0, 1e-12));
}

TEST_CASE_TEMPLATE("several images of one pair: sum equals a brute-force image sum", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    // N = 16 (3D) or 6 (2D), compressed in a skewed cell: the range exceeds half the cell.
    const int n = D == 3 ? 16 : 6;
    auto [scene, x] = random_scene<D, T>(n, D == 2 ? 1.1 : 1.3, 6, test::skewed_shape<D, T>());
    double brute = 0;
    int multi = 0;
    const auto& r = scene.radius();
    for (int a = 0; a < n; ++a)
        for (int b = a; b < n; ++b) {
            int images = 0;
            const int m = 4;
            Eigen::Matrix<int, D, 1> k = Eigen::Matrix<int, D, 1>::Constant(-m);
            while (true) {
                const vec<D, T> dr = x.template segment<D>(D * b) - x.template segment<D>(D * a) +
                                     scene.boundary().cell() * k.template cast<T>();
                const bool self_half = a != b || (k.array() != 0).any();
                int first = 0;
                while (first < D && k[first] == 0)
                    ++first;
                const bool keep = a != b || (self_half && first < D && k[first] > 0);
                const double sig = r[a] + r[b];
                if (keep && dr.norm() < sig) {
                    brute += 0.5 * std::pow(1 - dr.norm() / sig, 2);
                    ++images;
                }
                int ax = 0;
                for (; ax < D; ++ax) {
                    if (++k[ax] <= m)
                        break;
                    k[ax] = -m;
                }
                if (ax == D)
                    break;
            }
            multi += images > 1;
        }
    CHECK(multi > 0); // the case this test exists for
    CHECK(close(scene.energy(x), brute, 1e-13));
}

TEST_CASE_TEMPLATE("cell list finds exactly the brute-force pairs", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    for (const auto& shape : {mat<D, T>(mat<D, T>::Identity()), test::skewed_shape<D, T>()}) {
        auto [cells, x] =
            random_scene<D, T>(D == 2 ? 600 : 400, 0.5, 7, shape, {}, neighbour_method::cell_list);
        auto [brute, x2] = random_scene<D, T>(D == 2 ? 600 : 400, 0.5, 7, shape, {},
                                              neighbour_method::brute_force);
        REQUIRE(x == x2);
        auto key = [](const auto& c) {
            std::set<std::tuple<int, int, std::vector<int>>> s;
            for (const auto& p : c)
                s.insert({p.i, p.j, std::vector<int>(p.image.data(), p.image.data() + D)});
            return s;
        };
        const auto kc = key(cells.contacts(x)), kb = key(brute.contacts(x));
        CHECK(kc.size() > 50);
        CHECK(kc == kb);
        CHECK(cells.pair().list().used_cells());
        CHECK_FALSE(brute.pair().list().used_cells());
        // Moving every grain by less than skin/2 keeps the list exact without a rebuild.
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<double> u(-0.08, 0.08);
        for (Eigen::Index k = 0; k < x.size(); ++k)
            x[k] += u(rng);
        const long builds = cells.pair().list().builds();
        CHECK(close(cells.energy(x), brute.energy(x), 1e-13));
        CHECK(cells.pair().list().builds() == builds);
        x.array() += 0.2; // a uniform shift beyond skin/2 triggers a rebuild
        cells.energy(x);
        CHECK(cells.pair().list().builds() == builds + 1);
        // Growing the radii within the remaining skin keeps the list; beyond it, rebuilds.
        cells.scale_radius(T(1.05)); // radii grow by <= 0.035: 2 (0 + 0.035) <= 0.3
        brute.scale_radius(T(1.05));
        CHECK(close(cells.energy(x), brute.energy(x), 1e-13));
        CHECK(cells.pair().list().builds() == builds + 1);
        cells.scale_radius(T(1.3));
        brute.scale_radius(T(1.3));
        CHECK(close(cells.energy(x), brute.energy(x), 1e-13));
        CHECK(cells.pair().list().builds() == builds + 2);
    }
}

TEST_CASE_TEMPLATE("long double agrees with double", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto [sd, xd] = random_scene<D, double>(80, D == 2 ? 0.9 : 0.7, 8);
    auto [sl, xl] = random_scene<D, long double>(80, D == 2 ? 0.9 : 0.7, 8);
    CHECK(close<long double>(sl.energy(xl), static_cast<long double>(sd.energy(xd)), 1e-13L));
    CHECK(close<long double>(sl.pressure(xl), static_cast<long double>(sd.pressure(xd)), 1e-13L));
}

TEST_CASE_TEMPLATE("state layout, radii, packing fraction and affine deformation", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    using scene_t = periodic_scene<D, harmonic, T>;
    using radii = typename scene_t::radius_vector;
    CHECK_THROWS_AS(scene_t(periodic<D, T>::cube(T(4)), radii()), std::invalid_argument);
    CHECK_THROWS_AS(scene_t(periodic<D, T>::cube(T(4)), radii::Constant(3, T(0))),
                    std::invalid_argument);
    radii r(4);
    r << T(0.5), T(0.5), T(0.7), T(0.7);
    scene_t s(periodic<D, T>::cube(T(4)), r);
    static_assert(scene_t::dim == D && !scene_t::has_vertices);
    CHECK(s.size() == 4);
    CHECK(s.grain_dof() == D * 4);
    CHECK(s.dof() == D * 4); // a periodic cell appends no vertex coordinates
    T grains = 0;
    for (int k = 0; k < 4; ++k)
        grains += ball_volume<D, T>(r[k]);
    CHECK(close(s.packing_fraction(), grains / s.volume(), T(1e-15)));
    s.scale_radius(T(2));
    CHECK(close(s.packing_fraction(), grains * T(D == 2 ? 4 : 8) / s.volume(), T(1e-15)));
    s.set_radius(r);
    CHECK(s.radius() == r);

    // deform maps grains and cell by F: fractional coordinates, and so the energy, are unchanged
    typename scene_t::dof_vector x(D * 4);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0, 4);
    for (Eigen::Index k = 0; k < x.size(); ++k)
        x[k] = T(u(rng));
    const typename scene_t::dof_vector x0 = x;
    const mat<D, T> h0 = s.boundary().cell();
    mat<D, T> F = mat<D, T>::Identity();
    F(0, 1) = T(0.3);
    F(D - 1, D - 1) = T(0.9);
    s.deform(x, F);
    CHECK((s.boundary().cell() - F * h0).cwiseAbs().maxCoeff() <= T(1e-15));
    for (int k = 0; k < 4; ++k)
        CHECK((x.template segment<D>(D * k) - F * x0.template segment<D>(D * k))
                  .cwiseAbs()
                  .maxCoeff() <= T(1e-14));
    CHECK(close(s.volume(), h0.determinant() * F.determinant(), T(1e-14)));
}

namespace {
/// A term that lacks add_contacts: not an energy_term.
struct incomplete_term {
    static constexpr bool material = true, translation_invariant = true, rotation_invariant = true,
                          contact_term = false;
    template <class V>
    double energy(const V&) {
        return 0;
    }
};
} // namespace

TEST_CASE_TEMPLATE("a scene built from a list of term values (basic_scene) is the packing scene", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    using pair_t = pair_term<D, double, hertzian, periodic<D, double>>;
    using view_t = scene_view<D, double, periodic<D, double>>;
    static_assert(energy_term<pair_t, view_t, D, double>);
    static_assert(!energy_term<incomplete_term, view_t, D, double>);
    using packing = periodic_scene<D, hertzian>;
    using built = basic_scene<periodic<D, double>, pair_t>;
    // The declarations of the null space, rattlers and structure terms follow from the terms.
    static_assert(packing::translation_invariant && built::translation_invariant);
    static_assert(packing::has_contact_terms && !packing::has_structure_terms);
    static_assert(packing::term_count == 1);
    static_assert(!fixed_scene<D>::translation_invariant && fixed_scene<D>::has_contact_terms);
    static_assert(flexible_scene<D>::has_structure_terms && flexible_scene<D>::term_count == 3);

    auto [s, x] = random_scene<D, double, hertzian>(40, D == 2 ? 0.9 : 0.7, 11,
                                                    test::skewed_shape<D, double>());
    // The term as a value: its potential and skin travel with it.
    built b(s.boundary(), s.radius(), pair_t(hertzian{}, 0.3));
    Eigen::VectorXd g1, g2;
    CHECK(s.energy_gradient(x, g1) == b.energy_gradient(x, g2));
    CHECK(g1 == g2);
    CHECK(s.stress(x) == b.stress(x)); // both through the pair term's virial sum
    CHECK((Eigen::MatrixXd(s.hessian(x)) - Eigen::MatrixXd(b.hessian(x))).norm() == 0);
    CHECK(s.strain_hessian(x) == b.strain_hessian(x));
    CHECK(s.contacts(x).size() == b.contacts(x).size());
    // stress() = -dU/dF / V, the virial sum against the strain gradient.
    const mat<D, double> sigma = -b.strain_gradient(x) / b.volume();
    CHECK((b.stress(x) - sigma).norm() <= 1e-13 * sigma.norm());
    CHECK(sigma.norm() > 0);
    // A point may carry radius 0 (a node), never a negative one.
    Eigen::VectorXd bad = s.radius();
    bad[0] = -1;
    CHECK_THROWS_AS(built(s.boundary(), bad, pair_t()), std::invalid_argument);
}
