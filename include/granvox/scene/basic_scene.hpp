/// @file basic_scene.hpp  A scene built from a list of energy-term values over the points of a
/// boundary: the state layout, the sum of the terms and everything the minimisers, pressure
/// control and the elastic-tensor methods call. Nothing in it knows which terms it holds.
///
/// State layout (a flat vector x): point k's coordinates at D k .. D k + D-1 (grains, or the
/// nodes of a network), then the free boundary vertices' coordinates, D each, in vertex order
/// (their number is known at run time; none for a periodic cell or fixed walls).
/// Every term gives U, dU/dx, the sparse Hessian and the derivatives with respect to an affine
/// deformation gradient F applied to every point (x -> F x, cell H -> F H):
///   dU/dF_ab (D x D), d2U/dF_ab dF_cd (D^2 x D^2, index a D + b), d2U/dx dF_ab (dof x D^2).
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
#include "granvox/energy/contact.hpp"
#include "granvox/energy/hessian_sink.hpp"
#include "granvox/energy/term.hpp"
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

/// What a boundary policy declares: dimension, scalar, the geometry the points live in (a
/// periodic cell, or open space inside walls), its affine deformation and change of length unit,
/// whether it has vertices and whether its space is invariant under a uniform translation of the
/// points alone (a periodic cell, open space that holds nothing; not walls, which hold the grains
/// in place) and under a rotation of them (open space that holds nothing only).
template <class B>
concept boundary_policy = requires(const B& b, B& m, const mat<B::dim, typename B::scalar>& F) {
    requires spatial_dimension<B::dim>;
    typename B::geometry_type;
    { b.geometry() } -> std::convertible_to<const typename B::geometry_type&>;
    m.deform(F);
    m.dilate(typename B::scalar(1));
    { B::has_vertices } -> std::convertible_to<bool>;
    { B::translation_invariant } -> std::convertible_to<bool>;
    { B::rotation_invariant } -> std::convertible_to<bool>;
};

/// Points inside a boundary with the energy U = sum of Terms (energy/term.hpp). Satisfies
/// minimize::objective: dof(), energy_gradient(x, g).
///
/// A term is `material` when it belongs to the packing (pair, grain-wall, bonds): the stress sums
/// the material terms only; the shape energy of flexible walls holds the walls and is not part of
/// the grains' stress (the paper's virial, Eq. (7), sums the forces of grains on grains and
/// walls). Energy, gradient and Hessian, which the minimisers and the relaxation see, sum every
/// term. The strain derivatives dU/dF, d2U/dF dF and d2U/dx dF sum the terms of a term_set:
/// material (default; the grains' stress and its slope) or every term (the relaxed total energy).
///
/// Null space: the D uniform translations of the points are zero modes of H when the boundary's
/// space and every term are translation invariant (`translation_invariant`), and the
/// D (D - 1) / 2 rotations of the points when they are all rotation invariant
/// (`rotation_invariant`: a body that nothing holds); linear response removes exactly those
/// (`rigid_modes` of them). Rattlers exist only where some term is a `contact_term`.
///
/// Vertices: held vertices are not in the state; they keep the boundary's stored position and
/// move only with deform() and dilate(). Free vertices (flexible walls only) are in the state after
/// the points, in vertex order; set_free() changes which ones are free.
///
/// Radii: a grain's radius (positive); a point of a network that has no extent carries 0.
template <boundary_policy Boundary, class... Terms>
class basic_scene {
  public:
    using boundary_type = Boundary;
    using scalar = typename Boundary::scalar;
    static constexpr int dim = Boundary::dim;
    using geometry_type = typename Boundary::geometry_type;
    /// The energy terms, in the order given.
    using term_list = std::tuple<Terms...>;
    static constexpr std::size_t term_count = sizeof...(Terms);
    using dof_vector = Eigen::Matrix<scalar, Eigen::Dynamic, 1>;
    using radius_vector = Eigen::Matrix<scalar, Eigen::Dynamic, 1>;
    using vertex_matrix = Eigen::Matrix<scalar, dim, Eigen::Dynamic>;
    /// d2U/dF dF, rows and columns indexed a D + b for F_ab.
    using strain_matrix = Eigen::Matrix<scalar, dim * dim, dim * dim>;
    /// d2U/dx dF, one column per F_ab.
    using mixed_matrix = Eigen::Matrix<scalar, Eigen::Dynamic, dim * dim>;
    using view_type = scene_view<dim, scalar, Boundary>;
    static_assert(sizeof...(Terms) > 0, "a scene needs at least one energy term");
    static_assert((energy_term<Terms, view_type, dim, scalar> && ...),
                  "every term of a scene satisfies granvox::energy_term (energy/term.hpp)");

    /// Whether U is invariant under a uniform translation of the points (D zero modes of H).
    static constexpr bool translation_invariant =
        Boundary::translation_invariant && (Terms::translation_invariant && ...);
    /// Whether U is invariant under a rotation of the points (D (D - 1) / 2 zero modes of H).
    static constexpr bool rotation_invariant =
        Boundary::rotation_invariant && (Terms::rotation_invariant && ...);
    /// The rigid motions of the points that are zero modes of H at a balanced state (at most: the
    /// rotations of collinear points in 3D are 2, of a single point none; linear response counts
    /// the ones it removes by their rank).
    static constexpr int rigid_modes =
        (translation_invariant ? dim : 0) + (rotation_invariant ? dim * (dim - 1) / 2 : 0);
    static constexpr bool has_vertices = Boundary::has_vertices;
    /// Whether some term is not material (then the term_set::structure derivatives may be
    /// non-zero).
    static constexpr bool has_structure_terms = (!Terms::material || ...);
    /// Whether some term's contacts come and go with the state (then rattlers may exist).
    static constexpr bool has_contact_terms = (Terms::contact_term || ...);

    /// `radius`: one entry per point (its number; none for a scene of walls alone, such as the
    /// empty voxel of workflow/voxel_modes.hpp); terms in the order of Terms.
    basic_scene(Boundary b, radius_vector radius, Terms... terms)
        : boundary_(std::move(b)), radius_(std::move(radius)), terms_(std::move(terms)...) {
        if (radius_.size() > 0 && !(radius_.minCoeff() >= scalar(0)))
            throw std::invalid_argument("radii cannot be negative or NaN");
        if constexpr (has_vertices)
            if (boundary_.grains() >= 0 && boundary_.grains() != radius_.size())
                throw std::invalid_argument(
                    "the voxels of the boundary hold " + std::to_string(boundary_.grains()) +
                    " grains; the scene has " + std::to_string(radius_.size()));
        layout();
    }

    /// Number of points (grains or nodes).
    Eigen::Index size() const { return radius_.size(); }
    /// Point coordinates in the state, D N.
    Eigen::Index grain_dof() const { return dim * radius_.size(); }
    /// All degrees of freedom: points, then free boundary vertices.
    Eigen::Index dof() const { return grain_dof() + dim * free_vertices_; }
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
    const term_list& terms() const { return terms_; }
    /// Term I (mutable: a term may hold caches, such as a neighbour list).
    template <std::size_t I>
    auto& term() {
        return std::get<I>(terms_);
    }
    template <std::size_t I>
    const auto& term() const {
        return std::get<I>(terms_);
    }
    /// The term of type Term (one of Terms, listed once).
    template <class Term>
    Term& term_of() {
        return std::get<Term>(terms_);
    }
    template <class Term>
    const Term& term_of() const {
        return std::get<Term>(terms_);
    }

    void set_radius(radius_vector r) { radius_ = std::move(r); }
    /// Scales every radius by f.
    void scale_radius(scalar f) { radius_ *= f; }
    void set_cell(const mat<dim, scalar>& h) requires(!has_vertices) { boundary_.set_cell(h); }

    /// Positions of every boundary vertex (D x vertices()) in state x.
    vertex_matrix vertex_positions(const dof_vector& x) const {
        vertex_matrix p;
        if constexpr (has_vertices) {
            p = boundary_.vertices();
            for (int v = 0; v < vertices(); ++v)
                if (vertex_dof_[std::size_t(v)] >= 0)
                    p.col(v) = x.template segment<dim>(vertex_dof_[std::size_t(v)]);
        }
        return p;
    }

    /// Frees the vertices marked in `mask` and holds the others (flexible walls); returns the
    /// state with the same point and vertex positions in the new layout.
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
                y.template segment<dim>(vertex_dof_[std::size_t(v)]) = p.col(v);
        return y;
    }
    /// Holds every vertex where it is.
    dof_vector hold_vertices(const dof_vector& x) requires has_vertices {
        return set_free(x, std::vector<bool>(std::size_t(vertices()), false));
    }

    /// Volume (2D: area) of the cell or inside the walls, in state x.
    scalar volume(const dof_vector& x) const {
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
                    g.template segment<dim>(vertex_dof_[std::size_t(v)]) = gv.col(v);
        }
        return g;
    }

    /// The same for a scene without free vertices (whose volume does not depend on the state).
    scalar volume() const {
        if (free_vertices_ > 0)
            throw std::logic_error("the volume of a scene with free vertices depends on the state: "
                                   "call volume(x)");
        return boundary_.volume();
    }

    /// Packing fraction: sum of grain volumes / volume.
    scalar packing_fraction(const dof_vector& x) const { return grain_volume() / volume(x); }
    scalar packing_fraction() const { return grain_volume() / volume(); }

    grain_view<dim, scalar, geometry_type> view(const dof_vector& x) const {
        return {Eigen::Map<const Eigen::Matrix<scalar, dim, Eigen::Dynamic>>(x.data(), dim, size()),
                radius_, boundary_.geometry()};
    }

    /// U(x); writes g = dU/dx (the objective of the minimisers).
    scalar energy_gradient(const dof_vector& x, dof_vector& g) {
        g.setZero(dof());
        scalar u = 0;
        for_each_term<term_set::every>(
            x, [&](auto& t, const auto& v) { u += t.energy_gradient(v, g); });
        return u;
    }
    /// U(x), g = dU/dx and dU/d ln(lambda) at lambda = 1 for the uniform dilation x -> lambda x,
    /// H -> lambda H (= tr dU/dF of every term; -D V p where every term is material): what an
    /// objective with the cell's scale as a degree of freedom needs (packing/enthalpy.hpp). A
    /// term with a fused pass, energy_gradient(view, g, dilation) (the pair term), gives its
    /// share in the pass that gives g; any other adds the trace of its dU/dF. Scenes without
    /// vertices (a vertex in the state would have to dilate too).
    scalar energy_gradient_dilation(const dof_vector& x, dof_vector& g,
                                    scalar& dilation) requires(!has_vertices) {
        g.setZero(dof());
        scalar u = 0;
        dilation = 0;
        for_each_term<term_set::every>(x, [&](auto& t, const auto& v) {
            if constexpr (requires(scalar & w) { t.energy_gradient(v, g, w); }) {
                scalar w = 0;
                u += t.energy_gradient(v, g, w);
                dilation += w;
            } else {
                u += t.energy_gradient(v, g);
                mat<dim, scalar> f = mat<dim, scalar>::Zero();
                t.add_strain_gradient(v, f);
                dilation += f.trace();
            }
        });
        return u;
    }
    scalar energy(const dof_vector& x) {
        scalar u = 0;
        for_each_term<term_set::every>(x, [&](auto& t, const auto& v) { u += t.energy(v); });
        return u;
    }

    /// Virial stress Sigma = -(1/V) dU/dF of the material terms, V = volume(x) (compression
    /// positive; paper Eq. (7), wall vertices included). A term with add_virial(grains, w) adds
    /// -dU/dF itself (the pair term's virial sum); the others through add_strain_gradient.
    mat<dim, scalar> stress(const dof_vector& x) {
        mat<dim, scalar> w = mat<dim, scalar>::Zero();
        for_each_term<term_set::material>(x, [&](auto& t, const auto& v) {
            if constexpr (requires { t.add_virial(v.grains, w); })
                t.add_virial(v.grains, w);
            else {
                mat<dim, scalar> g = mat<dim, scalar>::Zero();
                t.add_strain_gradient(v, g);
                w -= g;
            }
        });
        return w / volume(x);
    }

    /// Pressure p = tr(Sigma) / D.
    scalar pressure(const dof_vector& x) { return stress(x).trace() / scalar(dim); }

    /// Sparse Hessian d2U/dx dx (dof x dof), every term.
    Eigen::SparseMatrix<scalar> hessian(const dof_vector& x) {
        std::vector<Eigen::Triplet<scalar>> t;
        for_each_term<term_set::every>(x,
                                       [&](auto& term, const auto& v) { term.add_hessian(v, t); });
        Eigen::SparseMatrix<scalar> h(dof(), dof());
        h.setFromTriplets(t.begin(), t.end());
        return h;
    }

    /// d2U/dx dx as a dense matrix, added without triplets (energy/hessian_sink.hpp): for small
    /// scenes (a voxel of a condensed tessellation), where sorting the triplets costs more than
    /// the terms.
    Eigen::Matrix<scalar, Eigen::Dynamic, Eigen::Dynamic> dense_hessian(const dof_vector& x) {
        Eigen::Matrix<scalar, Eigen::Dynamic, Eigen::Dynamic> h =
            Eigen::Matrix<scalar, Eigen::Dynamic, Eigen::Dynamic>::Zero(dof(), dof());
        dense_hessian_sink<scalar> sink{h};
        for_each_term<term_set::every>(
            x, [&](auto& term, const auto& v) { term.add_hessian(v, sink); });
        return h;
    }

    /// dU/dF_ab of the terms of `which` at F = I for x -> F x of every point (grains, vertices held
    /// or free; cell H -> F H). Of the material terms it equals -V Sigma.
    mat<dim, scalar> strain_gradient(const dof_vector& x, term_set which = term_set::material) {
        mat<dim, scalar> g = mat<dim, scalar>::Zero();
        for_each_term_of(which, x, [&](auto& t, const auto& v) { t.add_strain_gradient(v, g); });
        return g;
    }

    /// d2U/dF_ab dF_cd of the terms of `which` at F = I (affine, no relaxation).
    strain_matrix strain_hessian(const dof_vector& x, term_set which = term_set::material) {
        strain_matrix h = strain_matrix::Zero();
        for_each_term_of(which, x, [&](auto& t, const auto& v) { t.add_strain_hessian(v, h); });
        return h;
    }

    /// Xi = d2U/dx dF_ab of the terms of `which` at F = I (dof x D^2).
    mixed_matrix mixed_hessian(const dof_vector& x, term_set which = term_set::material) {
        mixed_matrix xi = mixed_matrix::Zero(dof(), dim * dim);
        for_each_term_of(which, x, [&](auto& t, const auto& v) { t.add_mixed_hessian(v, xi); });
        return xi;
    }

    /// Overlapping pairs and grain-wall contacts of configuration x.
    std::vector<contact<dim, scalar>> contacts(const dof_vector& x) {
        std::vector<contact<dim, scalar>> c;
        for_each_term<term_set::every>(x, [&](auto& t, const auto& v) { t.add_contacts(v, c); });
        return c;
    }

    /// What the terms see of state x (valid until the next call on this scene).
    view_type state_view(const dof_vector& x) {
        if constexpr (has_vertices) {
            vpos_ = boundary_.vertices();
            for (int v = 0; v < vertices(); ++v)
                if (vertex_dof_[std::size_t(v)] >= 0)
                    vpos_.col(v) = x.template segment<dim>(vertex_dof_[std::size_t(v)]);
        }
        return {view(x), boundary_, vpos_, vertex_dof_};
    }

    /// Calls f(term I, its view of state x): one term alone, for tests and diagnostics.
    template <std::size_t I, class F>
    decltype(auto) visit_term(const dof_vector& x, F&& f) {
        return f(std::get<I>(terms_), state_view(x));
    }

    /// Affine deformation of points, vertices and boundary, x -> F x, H -> F H.
    void deform(dof_vector& x, const mat<dim, scalar>& F) {
        check_size(x);
        if (!(F.determinant() > scalar(0)))
            throw std::invalid_argument("deform: the deformation gradient needs det F > 0");
        Eigen::Map<Eigen::Matrix<scalar, dim, Eigen::Dynamic>> xm(x.data(), dim, size());
        xm = F * xm;
        for (const int d : vertex_dof_)
            if (d >= 0)
                x.template segment<dim>(d) = F * x.template segment<dim>(d);
        boundary_.deform(F);
    }

    /// Moves every point to its periodic image nearest the origin (fractional coordinates in
    /// [-1/2, 1/2)): the same state, U, forces and stress unchanged, with the smallest |x|. The
    /// spacing of doubles grows with |x| (1.4e-14 for 64 <= |x| < 128, the box side of 2D
    /// N = 4096), and there one ulp of a position moves a force by more than the criterion
    /// 1e-14; centred, the largest |x| is half the box. A point already there keeps its
    /// coordinates bit for bit. Nothing to do without images: walls stay where they are. (A term
    /// that refers to images by index, such as bonds, must not be centred: centre() is for
    /// scenes whose terms find their pairs from the positions.)
    void centre(dof_vector& x) const {
        check_size(x);
        if constexpr (Boundary::has_images)
            for (Eigen::Index k = 0; k < size(); ++k)
                x.template segment<dim>(dim * k) =
                    boundary_.centred(vec<dim, scalar>(x.template segment<dim>(dim * k)));
    }

    /// A change of the unit of length by f: every position, the cell or the walls and their rest
    /// shape, and the lengths a term carries (a term with dilate(f): the bonds' rest lengths);
    /// radii unchanged, so for grains it is equivalent to growing them by 1/f.
    void dilate(dof_vector& x, scalar f) {
        check_size(x);
        if (!(f > scalar(0)))
            throw std::invalid_argument("dilate: the factor must be positive");
        x *= f;
        boundary_.dilate(f);
        std::apply(
            [&](auto&... t) {
                (
                    [&](auto& term) {
                        if constexpr (requires { term.dilate(f); })
                            term.dilate(f);
                    }(t),
                    ...);
            },
            terms_);
    }

    void check_size(const dof_vector& x) const {
        if (x.size() != dof())
            throw std::invalid_argument("state has " + std::to_string(x.size()) +
                                        " coordinates; the scene has " + std::to_string(dof()));
    }

  private:
    scalar grain_volume() const {
        scalar v = 0;
        for (Eigen::Index k = 0; k < radius_.size(); ++k)
            v += ball_volume<dim, scalar>(radius_[k]);
        return v;
    }

    /// Recomputes vertex_dof_ from the boundary's free mask.
    void layout() {
        vertex_dof_.assign(std::size_t(vertices()), -1);
        free_vertices_ = 0;
        if constexpr (has_vertices) {
            for (int v = 0; v < vertices(); ++v)
                if (boundary_.free()[std::size_t(v)])
                    vertex_dof_[std::size_t(v)] = int(grain_dof()) + dim * free_vertices_++;
            vpos_ = boundary_.vertices();
        }
    }

    /// Calls f(term, view) for every term of the set S.
    template <term_set S, class F>
    void for_each_term(const dof_vector& x, F&& f) {
        const view_type sv = state_view(x);
        std::apply(
            [&](auto&... term) {
                (
                    [&](auto& t) {
                        constexpr bool material = std::decay_t<decltype(t)>::material;
                        if constexpr (S == term_set::every || material == (S == term_set::material))
                            f(t, sv);
                    }(term),
                    ...);
            },
            terms_);
    }

    /// for_each_term of the set chosen at run time.
    template <class F>
    void for_each_term_of(term_set which, const dof_vector& x, F&& f) {
        switch (which) {
        case term_set::material:
            return for_each_term<term_set::material>(x, f);
        case term_set::structure:
            return for_each_term<term_set::structure>(x, f);
        case term_set::every:
            return for_each_term<term_set::every>(x, f);
        }
    }

    Boundary boundary_;
    radius_vector radius_;
    term_list terms_;
    std::vector<int> vertex_dof_;
    int free_vertices_ = 0;
    vertex_matrix vpos_; ///< every vertex's position in the state last evaluated
};

} // namespace granvox
