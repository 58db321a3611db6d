/// @file sample.hpp  Drawing k of n items without replacement, the same on every platform.
#pragma once

#include <cstdint>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <boost/random/uniform_int_distribution.hpp>

namespace granvox {

/// k distinct indices of 0 .. n-1 in the order drawn: a partial Fisher-Yates shuffle, each step
/// a Boost.Random uniform integer (a fixed algorithm, unlike std::uniform_int_distribution's) on
/// std::mt19937_64 seeded with `seed`. Throws std::invalid_argument if k > n.
inline std::vector<std::size_t> sample_without_replacement(std::size_t n, std::size_t k,
                                                           std::uint64_t seed) {
    if (k > n)
        throw std::invalid_argument("cannot draw " + std::to_string(k) + " of " +
                                    std::to_string(n) + " items");
    std::vector<std::size_t> items(n);
    std::iota(items.begin(), items.end(), std::size_t(0));
    std::mt19937_64 rng(seed);
    for (std::size_t j = 0; j < k; ++j) {
        boost::random::uniform_int_distribution<std::size_t> pick(j, n - 1);
        std::swap(items[j], items[pick(rng)]);
    }
    items.resize(k);
    return items;
}

} // namespace granvox
