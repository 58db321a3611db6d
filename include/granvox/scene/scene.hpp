/// @file scene.hpp  A scene: a state of degrees of freedom and a sum of energy terms, selected by
/// a compile-time boundary policy and pair potential.
///
/// State layout (a flat vector x): grain k's coordinates at D k .. D k + D-1, then the free
/// boundary vertices' coordinates (Boundary::vertex_dof of them; none for a periodic cell).
/// Energy: the grain-grain pair term, plus the boundary's own terms (none for a periodic cell).
/// Every term gives U, dU/dx, the sparse Hessian and the derivatives with respect to an affine
/// deformation gradient F applied to every point (x -> F x, cell H -> F H):
///   dU/dF_ab (D x D), d2U/dF_ab dF_cd (D^2 x D^2, index a D + b), d2U/dx dF_ab (dof x D^2).
/// Minimisers, pressure control and the elastic-tensor methods see only this interface.
#pragma once

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "granvox/boundary/periodic.hpp"
#include "granvox/energy/pair_term.hpp"

namespace granvox {

/// Volume of a D-ball of radius r: pi r^2 or 4/3 pi r^3.
template <int D, class T>
T ball_volume(T r) {
    if constexpr (D == 2)
        return std::numbers::pi_v<T> * r * r;
    else
        return T(4) / T(3) * std::numbers::pi_v<T> * r * r * r;
}

/// What a boundary policy declares: dimension, scalar, volume, affine deformation, the number of
/// free vertex coordinates it appends to the state, whether grains see periodic images and
/// whether U is invariant under a uniform translation of the grains.
template <class B>
concept boundary_policy = requires(const B& b, B& m, const mat<B::dim, typename B::scalar>& F) {
    requires spatial_dimension<B::dim>;
    { b.volume() } -> std::convertible_to<typename B::scalar>;
    m.deform(F);
    { B::vertex_dof } -> std::convertible_to<int>;
    { B::has_images } -> std::convertible_to<bool>;
    { B::translation_invariant } -> std::convertible_to<bool>;
};

/// Grains inside a boundary with a pair potential. Satisfies minimize::objective: dof(),
/// energy_gradient(x, g).
template <boundary_policy Boundary, class Potential = harmonic>
requires pair_potential<Potential, typename Boundary::scalar>
class scene {
  public:
    using boundary_type = Boundary;
    using potential_type = Potential;
    using scalar = typename Boundary::scalar;
    static constexpr int dim = Boundary::dim;
    using T = scalar;
    static constexpr int D = dim;
    using dof_vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    using radius_vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    /// d2U/dF dF, rows and columns indexed a D + b for F_ab.
    using strain_matrix = Eigen::Matrix<T, D * D, D * D>;
    /// d2U/dx dF, one column per F_ab.
    using mixed_matrix = Eigen::Matrix<T, Eigen::Dynamic, D * D>;

    static_assert(Boundary::has_images && Boundary::vertex_dof == 0,
                  "only the periodic boundary is implemented; walls append their own terms here");

    scene(Boundary b, radius_vector radius, Potential pot = {}, T skin = T(0.3),
          neighbour_method method = neighbour_method::automatic)
        : boundary_(std::move(b)), radius_(std::move(radius)), pair_(pot, skin, method) {
        if (radius_.size() < 1)
            throw std::invalid_argument("a scene needs at least one grain");
        if (!(radius_.minCoeff() > T(0)))
            throw std::invalid_argument("grain radii must be positive");
    }

    /// Number of grains.
    Eigen::Index size() const { return radius_.size(); }
    /// Grain coordinates in the state, D N.
    Eigen::Index grain_dof() const { return D * radius_.size(); }
    /// All degrees of freedom: grains, then free boundary vertices.
    Eigen::Index dof() const { return grain_dof() + Boundary::vertex_dof; }
    const Boundary& boundary() const { return boundary_; }
    const radius_vector& radius() const { return radius_; }
    const pair_term<D, T, Potential>& pair() const { return pair_; }
    T volume() const { return boundary_.volume(); }

    void set_radius(radius_vector r) { radius_ = std::move(r); }
    /// Scales every radius by f.
    void scale_radius(T f) { radius_ *= f; }
    void set_cell(const mat<D, T>& h) { boundary_.set_cell(h); }

    /// Packing fraction sum of grain volumes / cell volume.
    T packing_fraction() const {
        T v = 0;
        for (Eigen::Index k = 0; k < radius_.size(); ++k)
            v += ball_volume<D, T>(radius_[k]);
        return v / boundary_.volume();
    }

    grain_view<D, T> view(const dof_vector& x) const {
        return {Eigen::Map<const Eigen::Matrix<T, D, Eigen::Dynamic>>(x.data(), D, size()), radius_,
                boundary_};
    }

    /// U(x); writes g = dU/dx (the objective of the minimisers).
    T energy_gradient(const dof_vector& x, dof_vector& g) {
        g.setZero(dof());
        Eigen::Map<Eigen::Matrix<T, D, Eigen::Dynamic>> gm(g.data(), D, size());
        return pair_.energy_gradient(view(x), gm);
    }

    T energy(const dof_vector& x) { return pair_.energy(view(x)); }

    /// Virial stress Sigma = -(1/V) dU/de (compression positive; paper Eq. (7)).
    mat<D, T> stress(const dof_vector& x) {
        mat<D, T> w = mat<D, T>::Zero();
        pair_.add_virial(view(x), w);
        return w / boundary_.volume();
    }

    /// Pressure p = tr(Sigma) / D.
    T pressure(const dof_vector& x) { return stress(x).trace() / T(D); }

    /// Sparse Hessian d2U/dx dx (dof x dof).
    Eigen::SparseMatrix<T> hessian(const dof_vector& x) {
        std::vector<Eigen::Triplet<T>> t;
        pair_.add_hessian(view(x), t);
        Eigen::SparseMatrix<T> h(dof(), dof());
        h.setFromTriplets(t.begin(), t.end());
        return h;
    }

    /// dU/dF_ab at F = I for x -> F x, H -> F H. Equals -V Sigma (symmetric for central forces).
    mat<D, T> strain_gradient(const dof_vector& x) {
        mat<D, T> g = mat<D, T>::Zero();
        pair_.add_strain_gradient(view(x), g);
        return g;
    }

    /// d2U/dF_ab dF_cd at F = I (affine, no relaxation).
    strain_matrix strain_hessian(const dof_vector& x) {
        strain_matrix h = strain_matrix::Zero();
        pair_.add_strain_hessian(view(x), h);
        return h;
    }

    /// Xi = d2U/dx dF_ab at F = I (dof x D^2).
    mixed_matrix mixed_hessian(const dof_vector& x) {
        mixed_matrix xi = mixed_matrix::Zero(dof(), D * D);
        pair_.add_mixed_hessian(view(x), xi);
        return xi;
    }

    /// Overlapping pairs of configuration x.
    std::vector<contact<D, T>> contacts(const dof_vector& x) { return pair_.contacts(view(x)); }

    /// Affine deformation of boundary and grains, x -> F x, H -> F H.
    void deform(dof_vector& x, const mat<D, T>& F) {
        Eigen::Map<Eigen::Matrix<T, D, Eigen::Dynamic>> xm(x.data(), D, size());
        xm = F * xm;
        boundary_.deform(F);
    }

  private:
    Boundary boundary_;
    radius_vector radius_;
    pair_term<D, T, Potential> pair_;
};

/// Grains in a periodic cell.
template <int D, class Potential = harmonic, real_scalar T = double>
requires spatial_dimension<D> && pair_potential<Potential, T>
using periodic_scene = scene<periodic<D, T>, Potential>;

} // namespace granvox
