/// @file periodic.hpp  Periodic boundary: a general triclinic cell H (columns are the lattice
/// vectors), affine deformation, and the image shifts within a cutoff.
#pragma once

#include <cmath>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/dimension.hpp"

namespace granvox {

/// A periodic cell. Positions r = H s with fractional coordinates s; the images of r are
/// r + H n, n in Z^D. Invariant: det H > 0 and inverse == H^-1.
template <int D, real_scalar T = double>
requires spatial_dimension<D>
class periodic {
  public:
    static constexpr int dim = D;
    using scalar = T;
    /// Boundary-policy traits (scene/basic_scene.hpp): a periodic cell has no vertices and no
    /// energy of its own, grains interact through images, and U is invariant under a uniform
    /// translation of all grains (D global zero modes). The cell is its own pair geometry.
    static constexpr bool has_images = true;
    static constexpr bool translation_invariant = true;
    /// Rotating the grains alone, not the cell, changes their images.
    static constexpr bool rotation_invariant = false;
    static constexpr bool has_vertices = false;
    using geometry_type = periodic;

    periodic() : periodic(mat<D, T>::Identity()) {}
    /// A cell with lattice vectors the columns of h; throws std::invalid_argument if det h <= 0.
    explicit periodic(const mat<D, T>& h) { set_cell(h); }
    /// A cubic (square) cell of side L.
    static periodic cube(T side) { return periodic(mat<D, T>(side * mat<D, T>::Identity())); }

    const mat<D, T>& cell() const { return h_; }
    const periodic& geometry() const { return *this; }
    const mat<D, T>& inverse() const { return inv_; }
    T volume() const { return det_; }

    void set_cell(const mat<D, T>& h) {
        const T det = h.determinant();
        if (!(det > T(0)))
            throw std::invalid_argument("periodic cell must have a positive determinant");
        h_ = h;
        inv_ = h.inverse();
        det_ = det;
    }

    /// Affine deformation of the cell, H -> F H (positions follow as r -> F r).
    void deform(const mat<D, T>& F) { set_cell(F * h_); }

    /// A change of the unit of length by f: H -> f H.
    void dilate(T f) { set_cell(f * h_); }

    /// Perpendicular height of the cell along lattice direction a: 1 / |row a of H^-1|.
    T height(int a) const { return T(1) / inv_.row(a).norm(); }

    /// The periodic image of r inside the cell (fractional coordinates in [0, 1)), in Cartesian
    /// coordinates.
    vec<D, T> wrap(const vec<D, T>& r) const {
        using std::floor;
        vec<D, T> s = inv_ * r;
        for (int a = 0; a < D; ++a)
            s[a] -= floor(s[a]);
        return h_ * s;
    }

    /// The periodic image of r with fractional coordinates in [-1/2, 1/2): r - H n with
    /// n = floor(s + 1/2). r itself, bit for bit, when it is already there (n = 0).
    vec<D, T> centred(const vec<D, T>& r) const {
        using std::floor;
        const vec<D, T> s = inv_ * r;
        vec<D, T> n;
        for (int a = 0; a < D; ++a)
            n[a] = floor(s[a] + T(1) / T(2));
        if (n.isZero())
            return r;
        return r - h_ * n;
    }

    /// Every pair of grains may interact (neighbour/verlet_list.hpp).
    static constexpr bool interacts(int, int) { return true; }

    /// Calls f(n, dr + H n) for every image shift n with |dr + H n| < cutoff (n in Z^D). The
    /// scan covers |s_a + n_a| <= cutoff / height(a), which contains every such image.
    template <class F>
    void for_each_image(const vec<D, T>& dr, T cutoff, F&& f) const {
        using std::ceil, std::floor;
        const vec<D, T> s = inv_ * dr;
        Eigen::Matrix<int, D, 1> lo, hi;
        for (int a = 0; a < D; ++a) {
            const T reach = cutoff / height(a);
            lo[a] = int(ceil(-reach - s[a]));
            hi[a] = int(floor(reach - s[a]));
        }
        const T c2 = cutoff * cutoff;
        Eigen::Matrix<int, D, 1> n = lo;
        if ((hi - lo).minCoeff() < 0)
            return;
        while (true) {
            const vec<D, T> r = dr + h_ * n.template cast<T>();
            if (r.squaredNorm() < c2)
                f(n, r);
            int a = 0;
            for (; a < D; ++a) {
                if (++n[a] <= hi[a])
                    break;
                n[a] = lo[a];
            }
            if (a == D)
                break;
        }
    }

  private:
    mat<D, T> h_, inv_;
    T det_ = 0;
};

} // namespace granvox
