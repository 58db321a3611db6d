/// @file scene.hpp  A scene: a state of degrees of freedom and a sum of energy terms, selected by
/// a compile-time boundary policy and pair potential.
///
/// State layout (a flat vector x): grain k's coordinates at D k .. D k + D-1, then the free
/// boundary vertices' coordinates, D each, in vertex order (their number is known at run time;
/// none for a periodic cell or fixed walls).
/// Energy: the grain-grain pair term, plus the boundary's own terms (none for a periodic cell;
/// grain-wall for walls, and the shape energy for flexible walls).
/// Every term gives U, dU/dx, the sparse Hessian and the derivatives with respect to an affine
/// deformation gradient F applied to every point (x -> F x, cell H -> F H):
///   dU/dF_ab (D x D), d2U/dF_ab dF_cd (D^2 x D^2, index a D + b), d2U/dx dF_ab (dof x D^2).
/// Minimisers, pressure control and the elastic-tensor methods see only this interface.
#pragma once

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "granvox/boundary/periodic.hpp"
#include "granvox/energy/pair_term.hpp"
#include "granvox/energy/view.hpp"

namespace granvox {

/// Volume of a D-ball of radius r: pi r^2 or 4/3 pi r^3.
template <int D, class T>
T ball_volume(T r) {
    if constexpr (D == 2)
        return std::numbers::pi_v<T> * r * r;
    else
        return T(4) / T(3) * std::numbers::pi_v<T> * r * r * r;
}

/// What a boundary policy declares: dimension, scalar, the geometry the grains live in (a
/// periodic cell, or open space inside walls), its affine deformation and change of length unit,
/// its own energy terms (a std::tuple, empty for a periodic cell), whether it has vertices and
/// whether U is invariant under a uniform translation of the grains alone.
template <class B>
concept boundary_policy = requires(const B& b, B& m, const mat<B::dim, typename B::scalar>& F) {
    requires spatial_dimension<B::dim>;
    typename B::geometry_type;
    { b.geometry() } -> std::convertible_to<const typename B::geometry_type&>;
    m.deform(F);
    m.dilate(typename B::scalar(1));
    { B::has_vertices } -> std::convertible_to<bool>;
    { B::translation_invariant } -> std::convertible_to<bool>;
};

/// Grains inside a boundary with a pair potential. Satisfies minimize::objective: dof(),
/// energy_gradient(x, g).
///
/// Energy terms: the grain-grain pair term over the boundary's geometry, then the boundary's own
/// (Boundary::terms<Potential>: for walls the grain-wall term and, if flexible, the shape term).
/// A term is `material` when it belongs to the packing (pair, grain-wall): stress, dU/dF and the
/// strain derivatives used by the elastic tensor sum the material terms only; the shape energy of
/// flexible walls holds the walls and is not part of the grains' stress (the paper's virial,
/// Eq. (7), sums the forces of grains on grains and walls). Energy, gradient and Hessian, which
/// the minimisers and the relaxation see, sum every term; structure_mixed_hessian gives the
/// non-material terms' d2U/dx dF, which the relaxation of free vertices feels.
///
/// Vertices: held vertices are not in the state; they keep the boundary's stored position and
/// move only with deform() and dilate(). Free vertices (flexible walls only) are in the state after
/// the grains, in vertex order; set_free() changes which ones are free.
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
    using geometry_type = typename Boundary::geometry_type;
    using pair_type = pair_term<D, T, Potential, geometry_type>;
    /// The energy terms: the pair term, then the boundary's.
    using term_list =
        decltype(std::tuple_cat(std::declval<std::tuple<pair_type>>(),
                                std::declval<typename Boundary::template terms<Potential>>()));
    static constexpr std::size_t term_count = std::tuple_size_v<term_list>;
    using dof_vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    using radius_vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    using vertex_matrix = Eigen::Matrix<T, D, Eigen::Dynamic>;
    /// d2U/dF dF, rows and columns indexed a D + b for F_ab.
    using strain_matrix = Eigen::Matrix<T, D * D, D * D>;
    /// d2U/dx dF, one column per F_ab.
    using mixed_matrix = Eigen::Matrix<T, Eigen::Dynamic, D * D>;
    /// Whether U is invariant under a uniform translation of the grains (D zero modes of H).
    static constexpr bool translation_invariant = Boundary::translation_invariant;
    static constexpr bool has_vertices = Boundary::has_vertices;

    scene(Boundary b, radius_vector radius, Potential pot = {}, T skin = T(0.3),
          neighbour_method method = neighbour_method::automatic)
        : boundary_(std::move(b)), radius_(std::move(radius)),
          terms_(make_terms(pot, skin, method, std::make_index_sequence<term_count>{})) {
        if (radius_.size() < 1)
            throw std::invalid_argument("a scene needs at least one grain");
        if (!(radius_.minCoeff() > T(0)))
            throw std::invalid_argument("grain radii must be positive");
        if constexpr (has_vertices)
            if (boundary_.grains() >= 0 && boundary_.grains() != radius_.size())
                throw std::invalid_argument(
                    "the voxels of the boundary hold " + std::to_string(boundary_.grains()) +
                    " grains; the scene has " + std::to_string(radius_.size()));
        layout();
    }

    /// Number of grains.
    Eigen::Index size() const { return radius_.size(); }
    /// Grain coordinates in the state, D N.
    Eigen::Index grain_dof() const { return D * radius_.size(); }
    /// All degrees of freedom: grains, then free boundary vertices.
    Eigen::Index dof() const { return grain_dof() + D * free_vertices_; }
    /// Boundary vertices, held and free.
    int vertices() const {
        if constexpr (has_vertices)
            return int(boundary_.vertices().cols());
        else
            return 0;
    }
    /// Free boundary vertices (in the state).
    int free_vertices() const { return free_vertices_; }
    /// Where vertex v's coordinates start in the state, -1 if held.
    const std::vector<int>& vertex_dof() const { return vertex_dof_; }
    const Boundary& boundary() const { return boundary_; }
    const radius_vector& radius() const { return radius_; }
    const pair_type& pair() const { return std::get<0>(terms_); }
    const term_list& terms() const { return terms_; }

    void set_radius(radius_vector r) { radius_ = std::move(r); }
    /// Scales every radius by f.
    void scale_radius(T f) { radius_ *= f; }
    void set_cell(const mat<D, T>& h) requires(!has_vertices) { boundary_.set_cell(h); }

    /// Positions of every boundary vertex (D x vertices()) in state x.
    vertex_matrix vertex_positions(const dof_vector& x) const {
        vertex_matrix p;
        if constexpr (has_vertices) {
            p = boundary_.vertices();
            for (int v = 0; v < vertices(); ++v)
                if (vertex_dof_[std::size_t(v)] >= 0)
                    p.col(v) = x.template segment<D>(vertex_dof_[std::size_t(v)]);
        }
        return p;
    }

    /// Frees the vertices marked in `mask` and holds the others (flexible walls); returns the
    /// state with the same grain and vertex positions in the new layout.
    dof_vector set_free(const dof_vector& x, std::vector<bool> mask) requires has_vertices {
        check_size(x);
        const vertex_matrix p = vertex_positions(x);
        boundary_.vertices() = p;
        boundary_.set_free_mask(std::move(mask));
        layout();
        dof_vector y(dof());
        y.head(grain_dof()) = x.head(grain_dof());
        for (int v = 0; v < vertices(); ++v)
            if (vertex_dof_[std::size_t(v)] >= 0)
                y.template segment<D>(vertex_dof_[std::size_t(v)]) = p.col(v);
        return y;
    }
    /// Holds every vertex where it is.
    dof_vector hold_vertices(const dof_vector& x) requires has_vertices {
        return set_free(x, std::vector<bool>(std::size_t(vertices()), false));
    }

    /// Volume (2D: area) of the cell or inside the walls, in state x.
    T volume(const dof_vector& x) const {
        if constexpr (has_vertices)
            return boundary_.volume(vertex_positions(x));
        else
            return boundary_.volume();
    }
    /// dV/dx: non-zero on free vertices only (the volume of a scene without them is fixed).
    dof_vector volume_gradient(const dof_vector& x) const {
        dof_vector g = dof_vector::Zero(dof());
        if constexpr (has_vertices) {
            if (free_vertices_ == 0)
                return g;
            const vertex_matrix gv = boundary_.volume_gradient(vertex_positions(x));
            for (int v = 0; v < vertices(); ++v)
                if (vertex_dof_[std::size_t(v)] >= 0)
                    g.template segment<D>(vertex_dof_[std::size_t(v)]) = gv.col(v);
        }
        return g;
    }

    /// The same for a scene without free vertices (whose volume does not depend on the state).
    T volume() const {
        if (free_vertices_ > 0)
            throw std::logic_error("the volume of a scene with free vertices depends on the state: "
                                   "call volume(x)");
        return boundary_.volume();
    }

    /// Packing fraction: sum of grain volumes / volume.
    T packing_fraction(const dof_vector& x) const { return grain_volume() / volume(x); }
    T packing_fraction() const { return grain_volume() / volume(); }

    grain_view<D, T, geometry_type> view(const dof_vector& x) const {
        return {Eigen::Map<const Eigen::Matrix<T, D, Eigen::Dynamic>>(x.data(), D, size()), radius_,
                boundary_.geometry()};
    }

    /// U(x); writes g = dU/dx (the objective of the minimisers).
    T energy_gradient(const dof_vector& x, dof_vector& g) {
        g.setZero(dof());
        // The pair term called directly (the minimisers' hot loop: nothing between it and the
        // caller that could stop the compiler from inlining its pair loop), then the others.
        Eigen::Map<Eigen::Matrix<T, D, Eigen::Dynamic>> gm(g.data(), D, size());
        T u = std::get<0>(terms_).energy_gradient(view(x), gm);
        if constexpr (term_count > 1)
            for_each_term<false, 1>(x,
                                    [&](auto& t, const auto& v) { u += t.energy_gradient(v, g); });
        return u;
    }

    /// The same, and dU/d ln(lambda) at lambda = 1 for the uniform dilation x -> lambda x,
    /// H -> lambda H (= tr dU/dF = -D V p) from the same pass over the pairs: what an objective
    /// with the cell's scale as a degree of freedom needs (packing/enthalpy.hpp). Scenes whose
    /// only term is the pair term (a periodic cell).
    T energy_gradient_dilation(const dof_vector& x, dof_vector& g,
                               T& dilation) requires(term_count == 1 && !has_vertices) {
        g.setZero(dof());
        Eigen::Map<Eigen::Matrix<T, D, Eigen::Dynamic>> gm(g.data(), D, size());
        return std::get<0>(terms_).energy_gradient(view(x), gm, dilation);
    }
    T energy(const dof_vector& x) {
        T u = 0;
        for_each_term<false>(x, [&](auto& t, const auto& v) { u += t.energy(v); });
        return u;
    }

    /// Virial stress Sigma = -(1/V) dU/dF of the material terms, V = volume(x) (compression
    /// positive; paper Eq. (7), wall vertices included).
    mat<D, T> stress(const dof_vector& x) {
        mat<D, T> w = mat<D, T>::Zero();
        for_each_term<true>(x, [&](auto& t, const auto& v) {
            if constexpr (std::is_same_v<std::decay_t<decltype(t)>, pair_type>)
                t.add_virial(v.grains, w); // -dU/dF, computed as the virial sum
            else {
                mat<D, T> g = mat<D, T>::Zero();
                t.add_strain_gradient(v, g);
                w -= g;
            }
        });
        return w / volume(x);
    }

    /// Pressure p = tr(Sigma) / D.
    T pressure(const dof_vector& x) { return stress(x).trace() / T(D); }

    /// Sparse Hessian d2U/dx dx (dof x dof), every term.
    Eigen::SparseMatrix<T> hessian(const dof_vector& x) {
        std::vector<Eigen::Triplet<T>> t;
        for_each_term<false>(x, [&](auto& term, const auto& v) { term.add_hessian(v, t); });
        Eigen::SparseMatrix<T> h(dof(), dof());
        h.setFromTriplets(t.begin(), t.end());
        return h;
    }

    /// dU/dF_ab of the material terms at F = I for x -> F x of every point (grains, vertices held
    /// or free; cell H -> F H). Equals -V Sigma.
    mat<D, T> strain_gradient(const dof_vector& x) {
        mat<D, T> g = mat<D, T>::Zero();
        for_each_term<true>(x, [&](auto& t, const auto& v) { t.add_strain_gradient(v, g); });
        return g;
    }

    /// d2U/dF_ab dF_cd of the material terms at F = I (affine, no relaxation).
    strain_matrix strain_hessian(const dof_vector& x) {
        strain_matrix h = strain_matrix::Zero();
        for_each_term<true>(x, [&](auto& t, const auto& v) { t.add_strain_hessian(v, h); });
        return h;
    }

    /// Xi = d2U/dx dF_ab of the material terms at F = I (dof x D^2).
    mixed_matrix mixed_hessian(const dof_vector& x) {
        mixed_matrix xi = mixed_matrix::Zero(dof(), D * D);
        for_each_term<true>(x, [&](auto& t, const auto& v) { t.add_mixed_hessian(v, xi); });
        return xi;
    }

    /// d2U/dx dF_ab of the other terms (the shape energy of flexible walls); zero without them.
    mixed_matrix structure_mixed_hessian(const dof_vector& x) {
        mixed_matrix xi = mixed_matrix::Zero(dof(), D * D);
        for_each_term<false>(x, [&](auto& t, const auto& v) {
            if constexpr (!std::decay_t<decltype(t)>::material)
                t.add_mixed_hessian(v, xi);
        });
        return xi;
    }

    /// Whether some term is not material (then structure_mixed_hessian may be non-zero).
    static constexpr bool has_structure_terms = [] {
        return []<std::size_t... I>(std::index_sequence<I...>) {
            return (!std::tuple_element_t<I, term_list>::material || ... || false);
        }
        (std::make_index_sequence<term_count>{});
    }();

    /// Overlapping pairs and grain-wall contacts of configuration x.
    std::vector<contact<D, T>> contacts(const dof_vector& x) {
        std::vector<contact<D, T>> c;
        for_each_term<false>(x, [&](auto& t, const auto& v) { t.add_contacts(v, c); });
        return c;
    }

    /// What the terms see of state x (valid until the next call on this scene).
    scene_view<D, T, Boundary> state_view(const dof_vector& x) {
        if constexpr (has_vertices) {
            vpos_ = boundary_.vertices();
            for (int v = 0; v < vertices(); ++v)
                if (vertex_dof_[std::size_t(v)] >= 0)
                    vpos_.col(v) = x.template segment<D>(vertex_dof_[std::size_t(v)]);
        }
        return {view(x), boundary_, vpos_, vertex_dof_};
    }

    /// Calls f(term I, its view of state x): one term alone, for tests and diagnostics.
    template <std::size_t I, class F>
    decltype(auto) visit_term(const dof_vector& x, F&& f) {
        return f(std::get<I>(terms_), state_view(x));
    }

    /// Affine deformation of grains, vertices and boundary, x -> F x, H -> F H.
    void deform(dof_vector& x, const mat<D, T>& F) {
        check_size(x);
        if (!(F.determinant() > T(0)))
            throw std::invalid_argument("deform: the deformation gradient needs det F > 0");
        Eigen::Map<Eigen::Matrix<T, D, Eigen::Dynamic>> xm(x.data(), D, size());
        xm = F * xm;
        for (const int d : vertex_dof_)
            if (d >= 0)
                x.template segment<D>(d) = F * x.template segment<D>(d);
        boundary_.deform(F);
    }

    /// Moves every grain to its periodic image nearest the origin (fractional coordinates in
    /// [-1/2, 1/2)): the same state, U, forces and stress unchanged, with the smallest |x|. The
    /// spacing of doubles grows with |x| (1.4e-14 for 64 <= |x| < 128, the box side of 2D
    /// N = 4096), and there one ulp of a position moves a force by more than the criterion
    /// 1e-14; centred, the largest |x| is half the box. A grain already there keeps its
    /// coordinates bit for bit. Nothing to do without images: walls stay where they are.
    void centre(dof_vector& x) const {
        check_size(x);
        if constexpr (Boundary::has_images)
            for (Eigen::Index k = 0; k < size(); ++k)
                x.template segment<D>(D * k) =
                    boundary_.centred(vec<D, T>(x.template segment<D>(D * k)));
    }

    /// A change of the unit of length by f: every position, the cell or the walls and their rest
    /// shape (radii unchanged). Equivalent to growing the grains by 1/f.
    void dilate(dof_vector& x, T f) {
        check_size(x);
        if (!(f > T(0)))
            throw std::invalid_argument("dilate: the factor must be positive");
        x *= f;
        boundary_.dilate(f);
    }

  private:
    T grain_volume() const {
        T v = 0;
        for (Eigen::Index k = 0; k < radius_.size(); ++k)
            v += ball_volume<D, T>(radius_[k]);
        return v;
    }

    template <std::size_t... I>
    static term_list make_terms(const Potential& pot, T skin, neighbour_method method,
                                std::index_sequence<I...>) {
        return term_list{make_term<std::tuple_element_t<I, term_list>>(pot, skin, method)...};
    }
    template <class Term>
    static Term make_term(const Potential& pot, T skin, neighbour_method method) {
        if constexpr (std::is_same_v<Term, pair_type>)
            return Term(pot, skin, method);
        else if constexpr (std::is_constructible_v<Term, Potential>)
            return Term(pot);
        else
            return Term{};
    }

    /// Recomputes vertex_dof_ from the boundary's free mask.
    void layout() {
        vertex_dof_.assign(std::size_t(vertices()), -1);
        free_vertices_ = 0;
        if constexpr (has_vertices) {
            for (int v = 0; v < vertices(); ++v)
                if (boundary_.free()[std::size_t(v)])
                    vertex_dof_[std::size_t(v)] = int(grain_dof()) + D * free_vertices_++;
            vpos_ = boundary_.vertices();
        }
    }

    void check_size(const dof_vector& x) const {
        if (x.size() != dof())
            throw std::invalid_argument("state has " + std::to_string(x.size()) +
                                        " coordinates; the scene has " + std::to_string(dof()));
    }

    /// Calls f(term, view) for every term from First on (material ones only if MaterialOnly).
    template <bool MaterialOnly, std::size_t First = 0, class F>
    void for_each_term(const dof_vector& x, F&& f) {
        const scene_view<D, T, Boundary> sv = state_view(x);
        [&]<std::size_t... I>(std::index_sequence<I...>) {
            (
                [&](auto& term) {
                    if constexpr (!MaterialOnly || std::decay_t<decltype(term)>::material)
                        f(term, sv);
                }(std::get<First + I>(terms_)),
                ...);
        }
        (std::make_index_sequence<term_count - First>{});
    }

    Boundary boundary_;
    radius_vector radius_;
    term_list terms_;
    std::vector<int> vertex_dof_;
    int free_vertices_ = 0;
    vertex_matrix vpos_; ///< every vertex's position in the state last evaluated
};

/// Grains in a periodic cell.
template <int D, class Potential = harmonic, real_scalar T = double>
requires spatial_dimension<D> && pair_potential<Potential, T>
using periodic_scene = scene<periodic<D, T>, Potential>;

} // namespace granvox
