/// @file statistics.hpp  Spearman's rank correlation (how well a surrogate orders candidates,
/// packing/design.hpp) on Boost.Math's Pearson correlation, and the median of a sample.
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <boost/math/statistics/bivariate_statistics.hpp>

namespace granvox {

/// The ranks of v from 0, tied values sharing the mean of their ranks.
inline std::vector<double> ranks(const std::vector<double>& v) {
    const std::size_t n = v.size();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t i, std::size_t j) { return v[i] < v[j]; });
    std::vector<double> r(n);
    for (std::size_t i = 0; i < n;) {
        std::size_t j = i;
        while (j + 1 < n && v[order[j + 1]] == v[order[i]])
            ++j;
        for (std::size_t k = i; k <= j; ++k)
            r[order[k]] = 0.5 * double(i + j);
        i = j + 1;
    }
    return r;
}

/// Spearman's rank correlation of two samples: Pearson's correlation of their ranks. NaN for
/// fewer than two pairs or a constant sample. Throws std::invalid_argument on samples of
/// different sizes.
inline double rank_correlation(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size())
        throw std::invalid_argument("rank_correlation: samples of different sizes");
    const auto constant = [](const std::vector<double>& v) {
        return std::adjacent_find(v.begin(), v.end(), std::not_equal_to<>()) == v.end();
    };
    if (a.size() < 2 || constant(a) || constant(b))
        return std::numeric_limits<double>::quiet_NaN();
    return boost::math::statistics::correlation_coefficient(ranks(a), ranks(b));
}

/// The median of a sample (the mean of the middle two for an even size); NaN when empty.
inline double median(std::vector<double> v) {
    if (v.empty())
        return std::numeric_limits<double>::quiet_NaN();
    const std::size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(h), v.end());
    const double upper = v[h];
    if (v.size() % 2 == 1)
        return upper;
    return 0.5 * (*std::max_element(v.begin(), v.begin() + std::ptrdiff_t(h)) + upper);
}

} // namespace granvox
