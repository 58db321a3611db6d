/// @file verlet_list.test.cpp  The Verlet list itself: the cell-list build (half stencil, bins
/// sorted by counting) lists exactly the pairs of the brute-force build, each once, for cubic
/// and triclinic cells, exactly 3 bins on an axis and grains far outside the cell; the layout
/// (pairs with image 0 first) and the shifts; rebuilds are deterministic; grains in groups (a
/// tessellation's voxels) pair only within their group, in both builds.
#include <doctest/doctest.h>

#include <limits>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "granvox/boundary/open_space.hpp"
#include "granvox/neighbour/verlet_list.hpp"
#include "support/configs.hpp"

using namespace granvox;

namespace {

template <int D, class T>
struct setup {
    periodic<D, T> box;
    Eigen::Matrix<T, D, Eigen::Dynamic> x;
    Eigen::Matrix<T, Eigen::Dynamic, 1> r;
};

/// n grains with radii 0.5 / 0.7 in the cell scale * shape, fractional coordinates uniform in
/// [lo, hi) (outside [0, 1): unwrapped positions).
template <int D, class T>
setup<D, T> random_setup(int n, T scale, const mat<D, T>& shape, std::uint64_t seed, double lo,
                         double hi) {
    setup<D, T> s{periodic<D, T>(mat<D, T>(scale * shape)), {}, {}};
    s.x.resize(D, n);
    s.r.resize(n);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(lo, hi);
    for (int k = 0; k < n; ++k) {
        vec<D, T> f;
        for (int a = 0; a < D; ++a)
            f[a] = T(u(rng));
        s.x.col(k) = s.box.cell() * f;
        s.r[k] = k % 2 ? T(0.7) : T(0.5);
    }
    return s;
}

template <int D, class T>
std::vector<std::tuple<int, int, std::vector<int>>> pairs(const verlet_list<D, T>& l) {
    std::vector<std::tuple<int, int, std::vector<int>>> out;
    for (std::size_t k = 0; k < l.size(); ++k)
        out.emplace_back(l.i[k], l.j[k],
                         std::vector<int>(l.image[k].data(), l.image[k].data() + D));
    return out;
}

} // namespace

TEST_CASE_TEMPLATE("the cell list lists exactly the brute-force pairs, each once", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    // Side 5.2 with reach 2 * 0.7 + 0.3 = 1.7 gives exactly 3 bins a side in the cube; the
    // larger cells have more bins; fractional coordinates in [-2, 3) put grains several cells
    // away from the reference cell.
    const int n = D == 2 ? 300 : 400;
    int compared = 0,
        fell_back = 0; // cases where the cell list was used / fell back to brute force
    for (const T scale : {T(5.2), T(8.3), T(11.7)})
        for (const auto& shape : {mat<D, T>(mat<D, T>::Identity()), test::skewed_shape<D, T>()})
            for (const double lo : {0.0, -2.0}) {
                CAPTURE(scale);
                CAPTURE(lo);
                const auto s =
                    random_setup<D, T>(n, scale, shape, 11, lo, lo + 1.0 + (lo < 0 ? 4 : 0));
                verlet_list<D, T> cells(T(0.3), neighbour_method::cell_list);
                verlet_list<D, T> brute(T(0.3), neighbour_method::brute_force);
                cells.build(s.x, s.box, s.r);
                brute.build(s.x, s.box, s.r);
                if (shape == mat<D, T>::Identity()) // a skewed cell may have fewer bins
                    CHECK(cells.used_cells());
                if (!cells.used_cells()) {
                    ++fell_back;
                    continue;
                }
                ++compared;
                const auto pc = pairs(cells), pb = pairs(brute);
                const std::set<std::tuple<int, int, std::vector<int>>> sc(pc.begin(), pc.end()),
                    sb(pb.begin(), pb.end());
                CHECK(sc.size() == pc.size()); // no pair twice
                CHECK(sc == sb);
                CHECK(pc.size() > std::size_t(n));
                for (const auto& [i, j, m] : pc)
                    CHECK(i < j); // >= 3 bins: no grain meets its own image
            }
    MESSAGE(compared << " cell-list cases compared with brute force, " << fell_back
                     << " skewed cells too thin for 3 bins (brute force)");
    CHECK(compared + fell_back == 12);
    CHECK(compared >= 6); // every cubic cell uses the cell list
}

TEST_CASE_TEMPLATE("pairs with image 0 come first; shifts are H n and follow the cell", C,
                   GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    for (const auto method : {neighbour_method::cell_list, neighbour_method::brute_force}) {
        auto s = random_setup<D, T>(D == 2 ? 200 : 300, T(D == 2 ? 12 : 7.5),
                                    test::skewed_shape<D, T>(), 5, -0.3, 1.3);
        verlet_list<D, T> l(T(0.3), method);
        l.build(s.x, s.box, s.r);
        REQUIRE(l.direct() <= l.size());
        CHECK(l.direct() > 0);
        CHECK(l.direct() < l.size());
        for (std::size_t k = 0; k < l.size(); ++k) {
            CHECK((k < l.direct()) == l.image[k].isZero());
            CHECK((l.shift[k] - s.box.cell() * l.image[k].template cast<T>()).norm() <=
                  T(1e-12) * s.box.cell().norm());
        }
        // A small affine shear keeps the list and refreshes the shifts.
        mat<D, T> F = mat<D, T>::Identity();
        F(0, 1) = T(1e-3);
        s.box.deform(F);
        s.x = F * s.x;
        CHECK_FALSE(l.update(s.x, s.box, s.r));
        for (std::size_t k = 0; k < l.size(); ++k)
            CHECK((l.shift[k] - s.box.cell() * l.image[k].template cast<T>()).norm() <=
                  T(1e-12) * s.box.cell().norm());
    }
}

TEST_CASE_TEMPLATE("rebuilds are deterministic and reuse the list object", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    auto a = random_setup<D, T>(500, T(D == 2 ? 16 : 9), mat<D, T>(mat<D, T>::Identity()), 3, 0, 1);
    auto b = random_setup<D, T>(500, T(D == 2 ? 16 : 9), mat<D, T>(mat<D, T>::Identity()), 4, 0, 1);
    verlet_list<D, T> l1, l2;
    l1.build(a.x, a.box, a.r);
    l1.build(b.x, b.box, b.r); // a second build into the same object, over other positions
    l1.build(a.x, a.box, a.r);
    l2.build(a.x, a.box, a.r);
    CHECK(pairs(l1) == pairs(l2));
    CHECK(l1.direct() == l2.direct());
    CHECK(l1.builds() == 3);
    CHECK_FALSE(l1.needs_rebuild(a.x, a.box, a.r));
    Eigen::Matrix<T, D, Eigen::Dynamic> moved = a.x;
    moved(0, 7) += T(0.2); // beyond skin / 2
    CHECK(l1.needs_rebuild(moved, a.box, a.r));
    moved(0, 7) = a.x(0, 7) + T(0.1); // within skin / 2
    CHECK_FALSE(l1.needs_rebuild(moved, a.box, a.r));
    moved(0, 7) = std::numeric_limits<T>::quiet_NaN();
    CHECK(l1.needs_rebuild(moved, a.box, a.r));
}

TEST_CASE_TEMPLATE("grains in groups (a tessellation's voxels): both builds list exactly the pairs "
                   "within a group",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    using T = typename C::T;
    // Open space, grains spread over a box of side 12 in four groups by position along x (as
    // voxels side by side): pairs across a group boundary are within reach but never listed.
    const int n = D == 2 ? 300 : 400;
    const auto s = random_setup<D, T>(n, T(12), mat<D, T>::Identity(), 5, 0.0, 1.0);
    open_space<D, T> space(s.box.cell());
    std::vector<int> group(s.r.size());
    for (int k = 0; k < n; ++k)
        group[std::size_t(k)] = std::min(3, int(s.x(0, k) / T(3)));
    open_space<D, T> grouped = space;
    grouped.set_groups(group);
    verlet_list<D, T, open_space<D, T>> all(T(0.3), neighbour_method::brute_force);
    all.build(s.x, space, s.r);
    std::set<std::tuple<int, int, std::vector<int>>> expected;
    int across = 0;
    for (std::size_t k = 0; k < all.size(); ++k) {
        const int i = all.i[k], j = all.j[k];
        if (group[std::size_t(i)] == group[std::size_t(j)])
            expected.emplace(i, j, std::vector<int>(D, 0));
        else
            ++across;
    }
    CHECK(across > 10); // the groups do cut pairs
    for (const auto method : {neighbour_method::brute_force, neighbour_method::cell_list}) {
        verlet_list<D, T, open_space<D, T>> l(T(0.3), method);
        l.build(s.x, grouped, s.r);
        CHECK(l.used_cells() == (method == neighbour_method::cell_list));
        std::set<std::tuple<int, int, std::vector<int>>> got;
        for (std::size_t k = 0; k < l.size(); ++k)
            got.emplace(std::min(l.i[k], l.j[k]), std::max(l.i[k], l.j[k]),
                        std::vector<int>(l.image[k].data(), l.image[k].data() + D));
        CHECK(got.size() == l.size());
        CHECK(got == expected);
    }
}
