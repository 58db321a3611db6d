/// @file open_space.hpp  Open space: the geometry of grains held by walls. Grains see each other
/// directly, with no periodic images.
///
/// It carries a frame, a D x D matrix with positive determinant that follows every affine
/// deformation of the scene (H -> F H). The frame gives no boundary. It only tells the Verlet list
/// how far the scene has been deformed since the list was built (verlet_list::needs_rebuild),
/// exactly as a periodic cell does. For a voxel it is the matrix of the voxel's edge vectors.
/// Grains may be split into groups that do not see each other (the voxels of a tessellation).
#pragma once

#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/dimension.hpp"

namespace granvox {

/// Unbounded space with a deformable frame (no images, no energy of its own).
template <int D, real_scalar T = double>
requires spatial_dimension<D>
class open_space {
  public:
    static constexpr int dim = D;
    using scalar = T;
    /// Geometry trait (neighbour/verlet_list.hpp): pairs are direct, never through an image.
    static constexpr bool has_images = false;

    open_space() : open_space(mat<D, T>::Identity()) {}
    /// Throws std::invalid_argument if det frame <= 0.
    explicit open_space(const mat<D, T>& frame) { set_cell(frame); }

    const mat<D, T>& cell() const { return h_; }

    void set_cell(const mat<D, T>& h) {
        if (!(h.determinant() > T(0)))
            throw std::invalid_argument("the frame of open space must have a positive determinant");
        h_ = h;
    }

    /// H -> F H.
    void deform(const mat<D, T>& F) { set_cell(F * h_); }

    /// Groups of grains that interact only among themselves (a tessellation's voxels): group[i]
    /// of grain i. Empty (the default): every pair of grains may interact.
    void set_groups(std::vector<int> group) { group_ = std::move(group); }
    const std::vector<int>& groups() const { return group_; }

    /// Whether grains a and b may interact (the Verlet list skips the pairs that may not).
    bool interacts(int a, int b) const {
        return group_.empty() || group_[std::size_t(a)] == group_[std::size_t(b)];
    }

    /// Calls f(0, dr) if |dr| < cutoff: the only image of a separation in open space.
    template <class F>
    void for_each_image(const vec<D, T>& dr, T cutoff, F&& f) const {
        if (dr.squaredNorm() < cutoff * cutoff)
            f(Eigen::Matrix<int, D, 1>::Zero().eval(), dr);
    }

  private:
    mat<D, T> h_;
    std::vector<int> group_;
};

} // namespace granvox
