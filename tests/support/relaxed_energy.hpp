/// @file relaxed_energy.hpp  The energy definition of C checked by its meaning: second
/// differences of the relaxed total energy W(I + t E), every point strained by F = I + t E and
/// the free coordinates relaxed again, at t = +-h along E = E_m + E_n, against
/// C^E_mm + C^E_nn + 2 C^E_mn (m = n: 4 C^E_mm). The first-order term V s : E cancels.
#pragma once

#include <cmath>

#include <doctest/doctest.h>

#include "granvox/elastic/moduli.hpp"

namespace granvox::test {

/// Checks every pair (m, n) to `tol` |C|. `relax(scene, y)` relaxes y in place and returns
/// whether it converged.
template <class Scene, class Relax>
void check_relaxed_energy_hessian(const Scene& s, const typename Scene::dof_vector& x,
                                  const voigt_matrix<Scene::dim, double>& C, double h, double tol,
                                  Relax&& relax) {
    constexpr int D = Scene::dim;
    Scene s0 = s;
    const double V = s0.volume(x), w0 = s0.energy(x);
    auto relaxed = [&](const mat<D, double>& E, double t) {
        Scene sc = s;
        typename Scene::dof_vector y = x;
        sc.deform(y, mat<D, double>(mat<D, double>::Identity() + t * E));
        REQUIRE(relax(sc, y));
        return sc.energy(y);
    };
    for (int m = 0; m < voigt_size<D>; ++m)
        for (int n = m; n < voigt_size<D>; ++n) {
            const mat<D, double> E =
                elastic::strain_direction<D, double>(m) + elastic::strain_direction<D, double>(n);
            const double q = (relaxed(E, h) - 2 * w0 + relaxed(E, -h)) / (h * h * V);
            const double c = C(m, m) + C(n, n) + 2 * C(m, n);
            CAPTURE(m);
            CAPTURE(n);
            CHECK(std::abs(q - c) <= tol * C.norm());
        }
}

} // namespace granvox::test
