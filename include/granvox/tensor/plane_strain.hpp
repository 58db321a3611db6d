/// @file plane_strain.hpp  The plane-strain section of a 3D elastic tensor: the 2D tensor of
/// strains in the xy plane with the out-of-plane strains held at zero.
#pragma once

#include "granvox/tensor/voigt.hpp"

namespace granvox {

/// The rows and columns xx, yy, xy of a 3D Voigt matrix: the 2D tensor that maps an in-plane
/// strain (e_zz = e_yz = e_xz = 0) to the in-plane stress.
template <class T>
voigt_matrix<2, T> plane_strain_section(const voigt_matrix<3, T>& C) {
    constexpr int rows[3] = {voigt<3>.index[0][0], voigt<3>.index[1][1], voigt<3>.index[0][1]};
    voigt_matrix<2, T> c;
    for (int m = 0; m < 3; ++m)
        for (int n = 0; n < 3; ++n)
            c(m, n) = C(rows[m], rows[n]);
    return c;
}

} // namespace granvox
