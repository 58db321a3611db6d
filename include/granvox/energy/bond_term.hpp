/// @file bond_term.hpp  Permanent two-sided harmonic springs between points: U = sum_bonds
/// k/2 (l - l0)^2, l = |x_j + H n - x_i| through the bond's image shift n (in a space without
/// images the shift is not applied). A bond of length zero has no direction: the model refuses
/// one (model/spring_network.hpp). The term carries its bonds; energy, gradient, Hessian and strain
/// derivatives in closed form.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "granvox/core/dimension.hpp"
#include "granvox/energy/contact.hpp"
#include "granvox/energy/term.hpp"

namespace granvox {

/// One spring: points i and j (j seen through the image shift n of a periodic cell), rest
/// length l0 >= 0 and stiffness k > 0 (U = k/2 (l - l0)^2). i == j with n != 0 joins a point to
/// its own image.
template <int D, class T>
struct bond {
    int i = 0;
    int j = 0;
    Eigen::Matrix<int, D, 1> image = Eigen::Matrix<int, D, 1>::Zero();
    T rest = 0;
    T stiffness = 1;
};

/// Harmonic springs that pull and push (two-sided): a material term, translation invariant, with
/// no contacts that come and go (a node is never a rattler). Per bond, with r = x_j + H n - x_i,
/// l = |r|, u = r / l, t = dU/dr = k (l - l0) u and K = d2U/dr dr = k u u^T + k (l - l0)/l
/// (I - u u^T):
///   dU/dx_j = t = -dU/dx_i;  d2U/dx dx: +K on (i, i), (j, j), -K on (i, j), (j, i);
///   dU/dF_ab = t_a r_b;  d2U/dF_ab dF_cd = K_ac r_b r_d;
///   d2U/dx_jc dF_ab = K_ac r_b + t_a delta_bc = -d2U/dx_ic dF_ab
/// for x -> F x of every point and H -> F H (so r -> F r).
template <int D, class T>
class bond_term {
  public:
    static constexpr bool material = true;
    static constexpr bool translation_invariant = true;
    static constexpr bool rotation_invariant = true;
    static constexpr bool contact_term = false;

    bond_term() = default;
    /// Throws std::invalid_argument on a bond with a negative index, a negative or non-finite
    /// rest length, a stiffness that is not positive and finite, or i == j without an image.
    explicit bond_term(std::vector<bond<D, T>> bonds) : bonds_(std::move(bonds)) {
        using std::isfinite;
        for (std::size_t k = 0; k < bonds_.size(); ++k) {
            const auto& b = bonds_[k];
            const std::string where = "bond " + std::to_string(k) + ": ";
            if (b.i < 0 || b.j < 0)
                throw std::invalid_argument(where + "negative point index");
            if (!(b.rest >= T(0)) || !isfinite(b.rest))
                throw std::invalid_argument(where + "rest length must be finite and >= 0");
            if (!(b.stiffness > T(0)) || !isfinite(b.stiffness))
                throw std::invalid_argument(where + "stiffness must be finite and > 0");
            if (b.i == b.j && b.image.isZero())
                throw std::invalid_argument(where + "joins a point to itself (no image shift)");
        }
    }

    const std::vector<bond<D, T>>& bonds() const { return bonds_; }
    /// The largest point index a bond names (-1 without bonds): the scene must have more points.
    int max_index() const {
        int m = -1;
        for (const auto& b : bonds_)
            m = std::max({m, b.i, b.j});
        return m;
    }

    template <class View>
    T energy(const View& v) const {
        T u = 0;
        for (const auto& b : bonds_) {
            const T s = length(v, b) - b.rest;
            u += b.stiffness / T(2) * s * s;
        }
        return u;
    }

    template <class View, class G>
    T energy_gradient(const View& v, G& g) const {
        T u = 0;
        for (const auto& b : bonds_) {
            const vec<D, T> r = separation(v, b);
            const T l = r.norm();
            const T s = l - b.rest;
            u += b.stiffness / T(2) * s * s;
            const vec<D, T> t = (b.stiffness * s / l) * r;
            g.template segment<D>(D * b.j) += t;
            g.template segment<D>(D * b.i) -= t;
        }
        return u;
    }

    template <class View, class Sink>
    void add_hessian(const View& v, Sink& out) const {
        for (const auto& b : bonds_) {
            const mat<D, T> K = stiffness(separation(v, b), b);
            for (int p = 0; p < D; ++p)
                for (int q = 0; q < D; ++q) {
                    out.emplace_back(D * b.i + p, D * b.i + q, K(p, q));
                    out.emplace_back(D * b.j + p, D * b.j + q, K(p, q));
                    out.emplace_back(D * b.i + p, D * b.j + q, -K(p, q));
                    out.emplace_back(D * b.j + p, D * b.i + q, -K(p, q));
                }
        }
    }

    template <class View>
    void add_strain_gradient(const View& v, mat<D, T>& out) const {
        for (const auto& b : bonds_) {
            const vec<D, T> r = separation(v, b);
            out += tension(r, b) * r.transpose();
        }
    }

    template <class View, class M>
    void add_strain_hessian(const View& v, M& out) const {
        for (const auto& b : bonds_) {
            const vec<D, T> r = separation(v, b);
            const mat<D, T> K = stiffness(r, b);
            for (int a = 0; a < D; ++a)
                for (int bb = 0; bb < D; ++bb)
                    for (int c = 0; c < D; ++c)
                        for (int d = 0; d < D; ++d)
                            out(a * D + bb, c * D + d) += K(a, c) * r[bb] * r[d];
        }
    }

    template <class View, class M>
    void add_mixed_hessian(const View& v, M& xi) const {
        for (const auto& b : bonds_) {
            const vec<D, T> r = separation(v, b);
            const vec<D, T> t = tension(r, b);
            const mat<D, T> K = stiffness(r, b);
            for (int c = 0; c < D; ++c)
                for (int a = 0; a < D; ++a)
                    for (int bb = 0; bb < D; ++bb) {
                        const T val = K(a, c) * r[bb] + (bb == c ? t[a] : T(0));
                        xi(D * b.j + c, a * D + bb) += val;
                        xi(D * b.i + c, a * D + bb) -= val;
                    }
        }
    }

    /// A change of the unit of length by f (basic_scene::dilate): every rest length times f.
    void dilate(T f) {
        for (auto& b : bonds_)
            b.rest *= f;
    }

    /// Bonds are permanent: they are not contacts of the network analysis.
    template <class View>
    void add_contacts(const View&, std::vector<contact<D, T>>&) const {}

    /// r = x_j + H n - x_i of bond b in view v (H n only in a space with images).
    template <class View>
    static vec<D, T> separation(const View& v, const bond<D, T>& b) {
        const auto& x = v.grains.x;
        vec<D, T> r = x.col(b.j) - x.col(b.i);
        if constexpr (std::decay_t<decltype(v.grains.box)>::has_images)
            if (!b.image.isZero())
                r += v.grains.box.cell() * b.image.template cast<T>();
        return r;
    }

  private:
    template <class View>
    static T length(const View& v, const bond<D, T>& b) {
        return separation(v, b).norm();
    }
    static vec<D, T> tension(const vec<D, T>& r, const bond<D, T>& b) {
        const T l = r.norm();
        return (b.stiffness * (l - b.rest) / l) * r;
    }
    static mat<D, T> stiffness(const vec<D, T>& r, const bond<D, T>& b) {
        const T l = r.norm();
        const vec<D, T> u = r / l;
        const mat<D, T> uu = u * u.transpose();
        return b.stiffness * uu + (b.stiffness * (l - b.rest) / l) * (mat<D, T>::Identity() - uu);
    }

    std::vector<bond<D, T>> bonds_;
};

} // namespace granvox
