/// @file jammed.hpp  A jammed periodic packing for tests: N bidisperse grains placed at random
/// (seed) and driven to pressure p with FIRE 2.0 to max force 1e-14.
#pragma once

#include <cstdint>

#include "granvox/packing/jamming.hpp"

namespace granvox::test {

template <int D, class T = double>
struct jammed {
    periodic_scene<D, harmonic, T> scene;
    Eigen::Matrix<T, Eigen::Dynamic, 1> x;
    jamming_result<T> result;
};

template <int D, class T = double>
jammed<D, T> make_jammed(int n, double p, std::uint64_t seed,
                         jamming_protocol proto = jamming_protocol::fast) {
    jamming_params<T> prm;
    prm.protocol = proto;
    prm.target_pressure = T(p);
    const auto r = bidisperse_radii<T>(n);
    const auto box = cube_for_fraction<D, T>(r, prm.phi_start);
    jammed<D, T> j{
        periodic_scene<D, harmonic, T>(box, r), random_positions<D, T>(box, n, seed), {}};
    j.result = jam(j.scene, j.x, prm); // prm.minimiser: FIRE 2.0 to max force 1e-14
    return j;
}

} // namespace granvox::test
