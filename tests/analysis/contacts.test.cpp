/// @file contacts.test.cpp  Rattler removal and the isostatic count on hand-built contact
/// networks whose answer is known, in 2D and 3D.
#include <doctest/doctest.h>

#include <vector>

#include "granvox/analysis/contacts.hpp"
#include "support/configs.hpp"

using namespace granvox;

namespace {

template <int D>
contact<D, double> link(int i, int j) {
    return {i, j, Eigen::Matrix<int, D, 1>::Zero(), vec<D, double>::UnitX(), 0.01};
}

/// Every pair of grains 0 .. k-1 in contact: each has k - 1 contacts.
template <int D>
std::vector<contact<D, double>> clique(int k, int first = 0) {
    std::vector<contact<D, double>> c;
    for (int i = first; i < first + k; ++i)
        for (int j = i + 1; j < first + k; ++j)
            c.push_back(link<D>(i, j));
    return c;
}

} // namespace

TEST_CASE_TEMPLATE("a rigid clique keeps every grain; removal cascades along a chain", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    // D + 2 grains all touching: each has D + 1 contacts, none is a rattler.
    const int k = D + 2;
    auto net = analyse_contacts<D, double>(clique<D>(k), k);
    CHECK(net.n_rattlers == 0);
    CHECK(net.n_contacts == k * (k - 1) / 2);
    CHECK(net.isostatic_count() == D * (k - 1) + 1);
    CHECK(net.excess() == k * (k - 1) / 2 - (D * (k - 1) + 1));

    // A chain hanging off the clique: grain k touches clique grain 0, grain k+1 touches k, ...
    // Each chain grain has at most 2 < D + 1 contacts, so the whole chain goes, tip first, and
    // the clique's contact to it goes with it.
    auto c = clique<D>(k);
    c.push_back(link<D>(0, k));
    for (int g = k; g < k + 3; ++g)
        c.push_back(link<D>(g, g + 1));
    const int n = k + 4;
    net = analyse_contacts<D, double>(c, n);
    CHECK(net.n_rattlers == 4);
    for (int g = 0; g < n; ++g)
        CHECK(net.rattler[std::size_t(g)] == (g >= k));
    CHECK(net.n_contacts == k * (k - 1) / 2);
    CHECK(net.count[0] == k - 1);
    CHECK(net.contacts.size() == c.size()); // the raw list keeps every pair
}

TEST_CASE_TEMPLATE("a contact with a grain's own image counts twice", C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // Grain 0 touches its own image (D + 1) / 2 times (1 in 2D, 2 in 3D), each counting 2, and
    // grain 1 once; grain 1, with 1 contact, is a rattler.
    std::vector<contact<D, double>> c;
    for (int k = 0; k < (D + 1) / 2; ++k)
        c.push_back(link<D>(0, 0));
    c.push_back(link<D>(0, 1));
    const auto net = analyse_contacts<D, double>(c, 2);
    // 2D: grain 0 has 2 + 1 = 3 = D + 1 until grain 1 (1 contact) is removed, then 2 < 3: both go.
    // 3D: grain 0 has 2 * 2 + 1 = 5 >= 4; after grain 1 goes, 4 = D + 1: grain 0 stays.
    CHECK(net.rattler[1]);
    CHECK(net.rattler[0] == (D == 2));
    CHECK(net.count[0] == (D == 2 ? 0 : 4));
}

TEST_CASE_TEMPLATE("no contacts: every grain is a rattler and the isostatic count is 0", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto net = analyse_contacts<D, double>({}, 5);
    CHECK(net.n_rattlers == 5);
    CHECK(net.n_active() == 0);
    CHECK(net.isostatic_count() == 0);
    CHECK(net.n_contacts == 0);
    const auto two = analyse_contacts<D, double>(clique<D>(2), 2); // a pair: both rattle
    CHECK(two.n_rattlers == 2);
    CHECK(two.n_contacts == 0);
}
