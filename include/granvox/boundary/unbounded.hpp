/// @file unbounded.hpp  No boundary at all: points in open space that nothing holds (a free
/// cluster, a floating network). The energy then depends on the points' relative positions only,
/// so the D translations and, at a balanced state, the D (D - 1) / 2 rotations of the points are
/// zero modes of the Hessian; linear response removes all of them (elastic/linear_response.hpp).
///
/// The frame (open_space) follows affine deformations, as a periodic cell does, and its
/// determinant is the scene's volume: the reference volume that moduli per unit volume are
/// divided by. A free body's relaxed energy does not depend on the strain (every point may move,
/// so min_x U(F x) = min_y U(y)): its modulus tensor is zero, which is what the free networks'
/// test checks (tests/model/spring_network.test.cpp).
#pragma once

#include <Eigen/Dense>

#include "granvox/boundary/open_space.hpp"
#include "granvox/core/dimension.hpp"

namespace granvox {

/// Open space with a deformable frame and nothing that holds the points.
template <int D, real_scalar T = double>
requires spatial_dimension<D>
class unbounded {
  public:
    static constexpr int dim = D;
    using scalar = T;
    /// Boundary-policy traits (scene/basic_scene.hpp): no images, no vertices; U unchanged by a
    /// translation or a rotation of every point.
    static constexpr bool has_images = false;
    static constexpr bool translation_invariant = true;
    static constexpr bool rotation_invariant = true;
    static constexpr bool has_vertices = false;
    using geometry_type = open_space<D, T>;

    unbounded() = default;
    /// Throws std::invalid_argument if det frame <= 0.
    explicit unbounded(const mat<D, T>& frame) : geometry_(frame) {}

    const geometry_type& geometry() const { return geometry_; }
    const mat<D, T>& cell() const { return geometry_.cell(); }
    /// det frame.
    T volume() const { return geometry_.cell().determinant(); }
    void set_cell(const mat<D, T>& h) { geometry_.set_cell(h); }
    /// Frame -> F frame.
    void deform(const mat<D, T>& F) { geometry_.deform(F); }
    /// A change of the unit of length by f: frame -> f frame.
    void dilate(T f) { geometry_.deform(mat<D, T>(f * mat<D, T>::Identity())); }

  private:
    geometry_type geometry_;
};

} // namespace granvox
