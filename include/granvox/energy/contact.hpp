/// @file contact.hpp  One contact of the current configuration: a grain and its partner, another
/// grain (through an image shift in a periodic cell) or a wall face.
#pragma once

#include <Eigen/Dense>

#include "granvox/core/dimension.hpp"

namespace granvox {

template <int D, class T>
struct contact {
    int i;                          ///< grain
    int j;                          ///< partner grain (i == j: its own image), -1 for a wall
    Eigen::Matrix<int, D, 1> image; ///< image shift of j (zero for walls and in open space)
    vec<D, T> r;                    ///< to the partner: x_j + H n - x_i, or to the foot on the wall
    T overlap;     ///< delta = 1 - |r| / sigma > 0 (sigma_ij, or sigma_i at a wall)
    int face = -1; ///< the wall face, for j == -1

    bool wall() const { return j < 0; }
};

} // namespace granvox
