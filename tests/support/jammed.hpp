/// @file jammed.hpp  A jammed periodic packing for tests: N bidisperse grains placed at random
/// (seed) and driven to pressure p with FIRE 2.0 to max force 1e-14; the pressure's slope under
/// affine compression by central differences.
#pragma once

#include <cmath>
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

/// dp/d ln phi of scene at x under affine compression (scene::dilate, no relaxation), by central
/// differences with step h in ln phi: the independent route to affine_pressure_slope. A step
/// that opens or closes a contact sees the kink: h = 1e-6 was 0.8 % off for the 2D packing at
/// p = 1e-5 of tests/packing/jamming; 1e-8 stays below its smallest overlaps.
template <class Scene>
double affine_slope_difference(const Scene& scene, const Eigen::VectorXd& x, double h = 1e-8) {
    auto pressure_at = [&](double dlnphi) {
        Scene s = scene;
        Eigen::VectorXd y = x;
        s.dilate(y, std::exp(-dlnphi / Scene::dim));
        return double(s.pressure(y));
    };
    return (pressure_at(h) - pressure_at(-h)) / (2 * h);
}

} // namespace granvox::test
