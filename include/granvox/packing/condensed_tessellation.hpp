/// @file condensed_tessellation.hpp  A tessellation's relaxed state and moduli from its voxels'
/// super-elements: each voxel's grains eliminated onto its 2^D wall vertices and the strain, so
/// that an assignment of library packings costs small dense solves on the shared vertices
/// instead of a relaxation and a sparse factorisation of every grain.
///
/// Within a voxel, grains interact only with one another and with the voxel's own facets
/// (boundary/walls.hpp), so the Hessian of a tessellation is block-structured: the grain blocks
/// H_gg of the voxels are independent, coupled only through the free vertices f. With
/// Xi = d2U/dx dF of the material terms (grain pairs, grain-wall; the shape energy adds Xi_w on
/// the vertices), block elimination of the grains gives, exactly,
///   S   = sum_c [H_ww - H_wg H_gg^-1 H_gw]_c + H_w     (the free vertices' Schur complement),
///   B_c = [Xi_w - H_wg H_gg^-1 Xi_g]_c,   a_c = [Xi_g^T H_gg^-1 Xi_g]_c,
///   Xi^T H^-1 Xi_rhs = sum_c a_c + B^T S^-1 (B + Xi_w)   (B = sum_c B_c on the free vertices),
/// and every other input of linear response (dU/dF, d2U/dF dF, the volume's relaxation through
/// the free vertices) is a sum over voxels plus the shape energy's share (docs/PHYSICS.md
/// section 2, "Condensed tessellations"). The voxel's block (S_c, B_c, a_c, its dU/dF and d2U/dF
/// dF, the forces on its vertices) is its super-element; it depends on the voxel's state only, not
/// on where the voxel sits (every energy of a voxel depends on differences of its points).
///
/// Two evaluations of an assignment:
/// - `reference`: every voxel in its library state (grains as jammed, vertices at the corners),
///   its super-element computed once per library packing; the vertex solve alone, microseconds.
///   It is the tessellation's linear response exactly where that state is balanced: every vertex
///   held, or a homogeneous tessellation with interior vertices free. Elsewhere (voxels that
///   differ around a free vertex, or a freed exterior vertex, which the pressure pushes out) the
///   vertices move when the tessellation relaxes, and it is a model that sees where each voxel
///   sits, not the mean of the voxels' C.
/// - `exact`: the damped Newton of the whole tessellation (grains, rattlers too, and free
///   vertices: the trust region of minimize/newton.hpp, H + mu I), each step solved by the same
///   elimination: every voxel's grain block factorised, the free vertices' step from their Schur
///   complement, each voxel's grains from its block; every moved voxel re-condensed at its new
///   state; to the relaxation's force tolerance or, where it stalls, the round-off floor
///   (relaxed_within_floor); then C from the super-elements of the relaxed state, rattlers taken
///   out as linear response does. Where both reach the same minimum, the relaxed state and C are
///   those of simulate_tessellation (tested to 1e-10); the two damped Newtons may take different
///   paths to different minima (freed exterior vertices: 35 of 400 3D assignments,
///   docs/BENCHMARKS.md "Design search"). Where the iterations give up (`converged` false,
///   `failure` says why: no step lowers the energy or the max force, 100 steps) nothing falls
///   back by itself: the caller decides (simulate_tessellation is the reference route).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/clock.hpp"
#include "granvox/packing/tessellate.hpp"

namespace granvox {

/// One voxel's packing condensed onto its 2^D wall vertices and the strain, at one state.
template <int D, class T = double>
struct voxel_element {
    static constexpr int W = D * (1 << D); ///< vertex coordinates
    using dense = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
    using vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    vector state;                     ///< grains, then the vertices (the voxel's own frame)
    T energy = 0;                     ///< U at state (rattlers too)
    vector gradient;                  ///< dU/d(state): every grain (rattlers too), the vertices
    std::vector<Eigen::Index> active; ///< the non-rattler grains' coordinates in state
    Eigen::Matrix<T, W, W> S;         ///< H_ww - H_wg H_gg^-1 H_gw
    Eigen::Matrix<T, W, D * D> B;     ///< Xi_w - H_wg H_gg^-1 Xi_g
    elastic::strain_matrix<D, T> relaxation; ///< Xi_g^T H_gg^-1 Xi_g
    elastic::strain_matrix<D, T> affine;     ///< d2U/dF dF
    mat<D, T> G1;                            ///< dU/dF
    T xi_norm = 0, xi_asymmetry = 0;         ///< |Xi|, max |Xi(:, ab) - Xi(:, ba)|
    T max_grain_force = 0;                   ///< max |dU/dx| over the grains, rattlers included
    long rattlers = 0, contacts = 0, zero_pivots = 0, negative_pivots = 0; ///< of H_gg
    /// The blocks the relaxation's steps solve with: every grain coordinate (rattlers too) and
    /// the true Hessian, of which H_gg above is the rattler-free part.
    dense hgg, hgw;
    Eigen::Matrix<T, W, W> hww;
    bool complete = false; ///< the condensation above is filled (not only the relaxation's part)
};

/// Condenses one library packing's voxel at any state of its grains and vertices: a single-voxel
/// scene of the material terms alone (grain pairs, grain-wall) with every vertex free.
template <int D, class T = double>
class voxel_condenser {
  public:
    using pair_type = pair_term<D, T, harmonic, open_space<D, T>>;
    using scene_type = basic_scene<flexible_walls<D, T>, pair_type, wall_term<D, T, harmonic>>;
    using element = voxel_element<D, T>;
    using vector = typename element::vector;
    static constexpr int W = element::W;

    /// The voxel of packing p (at its own scale) in walls of the given form; rattlers removed
    /// (as linear response does) unless told not to.
    voxel_condenser(const voxel_packing<D, T>& p, wall_form form, bool remove_rattlers = true,
                    T pivot_tol = T(64) * std::numeric_limits<T>::epsilon())
        : scene_(flexible_walls<D, T>::voxel(p.h, form), p.radius, pair_type(),
                 wall_term<D, T, harmonic>()),
          remove_rattlers_(remove_rattlers), pivot_tol_(pivot_tol) {
        const vector x = Eigen::Map<const vector>(p.x.data(), p.x.size());
        reference_ = scene_.set_free(x, std::vector<bool>(std::size_t(1 << D), true));
    }

    /// The library state: grains as jammed, vertices at the voxel's corners.
    const vector& reference_state() const { return reference_; }

    /// What the relaxation needs at state y (grains, then the 2^D vertices): energy, forces,
    /// the Hessian's blocks.
    element blocks(const vector& y) {
        element e;
        e.state = y;
        e.gradient.resize(y.size());
        e.energy = scene_.energy_gradient(y, e.gradient);
        const Eigen::Index ng = scene_.grain_dof();
        e.max_grain_force = ng > 0 ? e.gradient.head(ng).cwiseAbs().maxCoeff() : T(0);
        const typename element::dense H = scene_.dense_hessian(y);
        e.hgg = H.topLeftCorner(ng, ng);
        e.hgw = H.topRightCorner(ng, W);
        e.hww = H.bottomRightCorner(W, W);
        return e;
    }

    /// The super-element at state y: blocks(y), then complete().
    element operator()(const vector& y) {
        element e = blocks(y);
        complete(e);
        return e;
    }

    /// Adds to e (from blocks()) its condensation: rattlers found and taken out as linear
    /// response does (radii shrunk by 1e-9: they touch nothing), H_gg of the others, S, B, a,
    /// dU/dF, d2U/dF dF.
    void complete(element& e) {
        using dense = typename element::dense;
        const vector& y = e.state;
        const Eigen::Index ng = scene_.grain_dof();
        const auto net = contact_network_of(scene_, y);
        e.rattlers = remove_rattlers_ ? net.n_rattlers : 0;
        e.contacts = net.n_contacts;
        std::optional<scene_type> without;
        dense H;
        if (e.rattlers > 0) {
            without.emplace(elastic::without_rattlers(scene_, net));
            H = without->dense_hessian(y);
        }
        scene_type& m = without ? *without : scene_;
        const auto xi = m.mixed_hessian(y);
        e.affine = m.strain_hessian(y);
        e.G1 = m.strain_gradient(y);
        e.active.clear();
        for (Eigen::Index k = 0; k < scene_.size(); ++k)
            if (e.rattlers == 0 || !net.rattler[std::size_t(k)])
                for (int a = 0; a < D; ++a)
                    e.active.push_back(D * k + a);
        const auto na = Eigen::Index(e.active.size());
        dense hgg(na, na), hgw(na, W), xig(na, D * D);
        for (Eigen::Index i = 0; i < na; ++i) {
            const Eigen::Index r = e.active[std::size_t(i)];
            for (Eigen::Index j = 0; j < na; ++j)
                hgg(i, j) =
                    without ? H(r, e.active[std::size_t(j)]) : e.hgg(r, e.active[std::size_t(j)]);
            hgw.row(i) = without ? dense(H.block(r, ng, 1, W)) : dense(e.hgw.row(r));
            xig.row(i) = xi.row(r);
        }
        e.xi_norm = xi.norm();
        e.xi_asymmetry = 0;
        for (int a = 0; a < D; ++a)
            for (int b = a + 1; b < D; ++b)
                e.xi_asymmetry =
                    std::max(e.xi_asymmetry, T((xi.col(a * D + b) - xi.col(b * D + a)).norm()));
        e.S = without ? Eigen::Matrix<T, W, W>(H.bottomRightCorner(W, W)) : e.hww;
        e.B = xi.bottomRows(W);
        e.relaxation.setZero();
        e.zero_pivots = e.negative_pivots = 0;
        e.complete = true;
        if (na == 0)
            return;
        const Eigen::LDLT<dense> grains(hgg);
        count_pivots(grains.vectorD(), e.zero_pivots, e.negative_pivots);
        const dense lw = grains.solve(hgw), lx = grains.solve(xig);
        e.S -= hgw.transpose() * lw;
        e.S = (e.S + e.S.transpose()).eval() / T(2);
        e.B -= hgw.transpose() * lx;
        e.relaxation = xig.transpose() * lx;
    }

    /// Counts the zero (|d| <= pivot_tol max |d|) and negative pivots d of an LDL^T.
    void count_pivots(const typename element::vector& d, long& zero, long& negative) const {
        const linalg::inertia in = linalg::count_inertia(d, pivot_tol_);
        zero += in.zero;
        negative += in.negative;
    }

  private:
    scene_type scene_;
    typename element::vector reference_;
    bool remove_rattlers_;
    T pivot_tol_;
};

/// How condensed_tessellation::evaluate treats the vertices' motion (see the file comment).
enum class condensation { reference, exact };

/// An assignment evaluated by its super-elements.
template <int D, class T = double>
struct condensed_result {
    voigt_matrix<D, T> C_energy = voigt_matrix<D, T>::Zero(), C_stress = voigt_matrix<D, T>::Zero();
    condensation mode = condensation::exact;
    bool converged = false; ///< exact: the max force reached the relaxation's tolerance
    std::string failure;    ///< exact: why the Newton iterations gave up ("" if they did not)
    T energy = 0;           ///< U of the state C is taken at (every term)
    T max_force = 0;        ///< max |dU/dx| of the state C is taken at
    /// Where the Newton steps stalled above the tolerance but within the round-off floor
    /// (relaxed_within_floor): that floor; else 0.
    T force_floor = 0;
    T vertex_motion = 0;  ///< largest displacement of a free vertex from its corner
    long iterations = 0;  ///< Newton steps
    long evaluations = 0; ///< voxels re-condensed
    long zero_pivots = 0, negative_pivots = 0; ///< of every H_gg and of S (the inertia of H)
    long rattlers = 0, contacts = 0;
    bool contacts_changed =
        false; ///< some voxel's contacts or rattlers differ from its library state
    double seconds = 0;

    const voigt_matrix<D, T>& C(elastic::definition d) const {
        return d == elastic::definition::energy ? C_energy : C_stress;
    }
};

/// The super-elements of a library and the tessellation they fill (n^D voxels, the settings of
/// simulate_tessellation): evaluates assignments of the library by block elimination, and
/// simulates them (exact, or simulate_tessellation where the condensed route gives up).
template <int D, class T = double>
class condensed_tessellation {
  public:
    using element = voxel_element<D, T>;
    using vector = typename element::vector;
    using dense = typename element::dense;
    static constexpr int W = element::W;

    /// `library`: packings of one voxel shape, scaled here onto the first one's voxel
    /// (scaled_library, the scale rule of packing/tessellate.hpp; a factor of exactly 1 for a
    /// library scaled already). Throws std::invalid_argument for the method finite (only linear
    /// response condenses), an empty library, packings of another shape, or settings
    /// simulate_tessellation refuses.
    condensed_tessellation(std::vector<voxel_packing<D, T>> library, int n,
                           const tessellation_settings<T>& set)
        : library_(scaled_library(std::move(library))), n_(n), set_(set),
          shape_(make_shape_scene(library_, n, set)) {
        if (set.measure.method != elastic::method::linear)
            throw std::invalid_argument("a condensed tessellation gives C by linear response, not "
                                        "by finite strains");
        for (const auto& p : library_) {
            condensers_.emplace_back(p, set.form, set.measure.linear.remove_rattlers,
                                     set.measure.linear.pivot_tol);
            reference_.push_back(condensers_.back()(condensers_.back().reference_state()));
        }
        shape_reference_ = shape_.second;
        free_dof_ = shape_.first.dof(); // the shape scene has no grains: D per free vertex
        for (const int d : shape_.first.vertex_dof())
            free_slot_.push_back(d >= 0 ? d / D : -1);
        shape_at_reference_ = shape_at(shape_reference_);
    }

    int n() const { return n_; }
    const std::vector<voxel_packing<D, T>>& library() const { return library_; }
    const tessellation_settings<T>& settings() const { return set_; }
    /// Library packing k's super-element in its library state.
    const element& reference(int k) const { return reference_.at(std::size_t(k)); }
    /// Free vertex coordinates of the tessellation.
    Eigen::Index free_dof() const { return free_dof_; }

    /// The moduli of assignment `assign` (voxel index sum_a c_a n^a -> library packing).
    condensed_result<D, T> evaluate(const std::vector<int>& assign,
                                    condensation mode = condensation::exact,
                                    long max_iterations = 100) {
        const auto t0 = std::chrono::steady_clock::now();
        check_assignment<D>(assign, n_, library_.size());
        condensed_result<D, T> out;
        out.mode = mode;
        const std::size_t cells = assign.size();
        std::vector<const element*> current(cells);
        std::vector<std::optional<element>> owned(cells);
        for (std::size_t c = 0; c < cells; ++c)
            current[c] = &reference_[std::size_t(assign[c])];
        vector xs = shape_reference_; // the free vertex coordinates (the shape scene's state)
        shape_values walls = shape_at_reference_;
        vector g;
        out.max_force = residual(current, walls, g);
        if (mode == condensation::exact) {
            relax(assign, current, owned, xs, walls, g, out, max_iterations);
            if (out.iterations > 0 && free_dof_ > 0)
                walls = shape_at(xs);
            for (std::size_t c = 0; c < cells; ++c)
                if (owned[c] && !owned[c]->complete)
                    condensers_[std::size_t(assign[c])].complete(*owned[c]);
        }

        out.energy = walls.energy;
        for (const auto* el : current)
            out.energy += el->energy;

        // Linear response from the super-elements of the state reached.
        elastic::strain_matrix<D, T> affine = elastic::strain_matrix<D, T>::Zero(),
                                     relaxation = elastic::strain_matrix<D, T>::Zero();
        mat<D, T> G1 = mat<D, T>::Zero();
        dense B = dense::Zero(free_dof_, D * D);
        T xi_norm = walls.xi.norm(), xi_asym = asymmetry_of(walls.xi);
        for (std::size_t c = 0; c < cells; ++c) {
            const element& e = *current[c];
            affine += e.affine;
            relaxation += e.relaxation;
            G1 += e.G1;
            scatter(c, e.B, B);
            xi_norm = std::max(xi_norm, e.xi_norm);
            xi_asym = std::max(xi_asym, e.xi_asymmetry);
            out.zero_pivots += e.zero_pivots;
            out.negative_pivots += e.negative_pivots;
            out.rattlers += e.rattlers;
            out.contacts += e.contacts;
            const element& r = reference_[std::size_t(assign[c])];
            out.contacts_changed =
                out.contacts_changed || e.contacts != r.contacts || e.rattlers != r.rattlers;
        }
        // Columns ab and ba of Xi agree for a rotation-invariant energy: averaged, as linear
        // response does (Q the average), checked rather than assumed.
        elastic::strain_matrix<D, T> Q = elastic::strain_matrix<D, T>::Identity();
        if (xi_asym <= T(1e3) * std::numeric_limits<T>::epsilon() * xi_norm)
            for (int a = 0; a < D; ++a)
                for (int b = 0; b < D; ++b)
                    if (a != b) {
                        Q(a * D + b, a * D + b) = T(0.5);
                        Q(b * D + a, a * D + b) = T(0.5);
                    }
        elastic::strain_matrix<D, T> g2_relax = Q.transpose() * relaxation * Q,
                                     energy_relax = g2_relax;
        mat<D, T> volume_relaxation = mat<D, T>::Zero();
        const bool structure = free_dof_ > 0;
        if (structure) {
            Eigen::LDLT<dense> ldlt(schur(current, walls));
            count_pivots(ldlt.vectorD(), out.zero_pivots, out.negative_pivots);
            const dense Br = (B + walls.xi) * Q, Bm = B * Q;
            const dense u = ldlt.solve(Br);
            g2_relax += Bm.transpose() * u;
            energy_relax += Br.transpose() * u;
            energy_relax = (energy_relax + energy_relax.transpose()).eval() / T(2);
            const vector w = -(u.transpose() * walls.volume_gradient) / walls.volume;
            for (int q = 0; q < D * D; ++q)
                volume_relaxation(q / D, q % D) = w[q];
            out.vertex_motion = (xs - shape_reference_).cwiseAbs().maxCoeff();
        } else {
            g2_relax = (g2_relax + g2_relax.transpose()).eval() / T(2);
            energy_relax = g2_relax;
        }
        out.C_energy =
            elastic::energy_moduli<D, T>(affine + walls.affine - energy_relax, walls.volume);
        out.C_stress = elastic::stress_moduli<D, T>(affine - g2_relax, G1, walls.volume,
                                                    structure ? &volume_relaxation : nullptr);
        out.seconds = seconds_since(t0);
        return out;
    }

  private:
    /// The walls alone: the shape energy over the mesh, no grains.
    using shape_scene = basic_scene<flexible_walls<D, T>, shape_term<D, T>>;

    /// What the shape energy gives at a state of the free vertices.
    struct shape_values {
        T energy = 0;
        vector gradient;                     ///< over the free vertices
        dense hessian, xi;                   ///< over the free vertices
        elastic::strain_matrix<D, T> affine; ///< d2U_w/dF dF
        T volume = 0;                        ///< the tessellation's
        vector volume_gradient;              ///< over the free vertices
    };

    /// The walls of the tessellation without grains: the shape energy over the whole mesh, the
    /// free vertices of the settings in its state.
    static std::pair<shape_scene, vector>
    make_shape_scene(const std::vector<voxel_packing<D, T>>& library, int n,
                     const tessellation_settings<T>& set) {
        if (library.empty())
            throw std::invalid_argument("a condensed tessellation needs a library packing");
        const mat<D, T> h = library.front().h;
        auto w = shape_scene::boundary_type::tessellation(
            h, n, std::vector<int>(std::size_t(lattice_cells<D>(n)), 0), set.form);
        auto shape = wall_shape<D, T>::flex(w.mesh(), set.plane);
        shape_scene s(std::move(w), typename shape_scene::radius_vector(0),
                      shape_term<D, T>(std::move(shape)));
        vector x = s.set_free(vector(0), free_mask_of(s.boundary().mesh(), set));
        return {std::move(s), std::move(x)};
    }

    /// The shape energy and its gradient at xs; with `full`, everything else too.
    shape_values shape_at(const vector& xs, bool full = true) {
        auto& s = shape_.first;
        shape_values v;
        v.gradient = vector::Zero(free_dof_);
        v.energy = s.energy_gradient(xs, v.gradient);
        if (!full)
            return v;
        v.hessian = s.dense_hessian(xs);
        v.xi = s.mixed_hessian(xs, term_set::every);
        v.affine = s.strain_hessian(xs, term_set::every);
        v.volume = s.volume(xs);
        v.volume_gradient = s.volume_gradient(xs);
        return v;
    }

    static T asymmetry_of(const dense& xi) {
        T a = 0;
        for (int p = 0; p < D; ++p)
            for (int q = p + 1; q < D; ++q)
                a = std::max(a, T((xi.col(p * D + q) - xi.col(q * D + p)).norm()));
        return a;
    }

    /// Rows of a voxel's vertex coordinates (W of them) added into the free vertices' rows.
    template <class Local, class Free>
    void scatter(std::size_t c, const Local& w, Free& into) const {
        const auto& vs = shape_.first.boundary().mesh().cells[c].vertices;
        for (int k = 0; k < (1 << D); ++k) {
            const int f = free_slot_[std::size_t(vs[std::size_t(k)])];
            if (f >= 0)
                into.middleRows(D * f, D) += w.middleRows(D * k, D);
        }
    }
    /// Voxel c's entries of a free-vertex vector (zero at its held vertices).
    Eigen::Matrix<T, W, 1> gather(std::size_t c, const vector& dv) const {
        Eigen::Matrix<T, W, 1> w = Eigen::Matrix<T, W, 1>::Zero();
        const auto& vs = shape_.first.boundary().mesh().cells[c].vertices;
        for (int k = 0; k < (1 << D); ++k) {
            const int f = free_slot_[std::size_t(vs[std::size_t(k)])];
            if (f >= 0)
                w.template segment<D>(D * k) = dv.template segment<D>(D * f);
        }
        return w;
    }

    /// The forces of the state (every grain's, rattlers too, and the free vertices' in g): the
    /// largest.
    T residual(const std::vector<const element*>& current, const shape_values& walls,
               vector& g) const {
        g = walls.gradient;
        T force = 0;
        for (std::size_t c = 0; c < current.size(); ++c) {
            scatter(c, current[c]->gradient.tail(W), g);
            force = std::max(force, current[c]->max_grain_force);
        }
        return free_dof_ > 0 ? std::max(force, T(g.cwiseAbs().maxCoeff())) : force;
    }

    /// Adds voxel c's block over its vertices (W x W) into the free vertices' rows and columns.
    template <class Local>
    void add_block(std::size_t c, const Local& sc, dense& S) const {
        const auto& vs = shape_.first.boundary().mesh().cells[c].vertices;
        for (int k = 0; k < (1 << D); ++k) {
            const int fk = free_slot_[std::size_t(vs[std::size_t(k)])];
            for (int l = 0; l < (1 << D) && fk >= 0; ++l) {
                const int fl = free_slot_[std::size_t(vs[std::size_t(l)])];
                if (fl >= 0)
                    S.block(D * fk, D * fl, D, D) += sc.block(D * k, D * l, D, D);
            }
        }
    }

    /// S over the free vertices of the super-elements: the shape energy's Hessian and each
    /// voxel's Schur complement.
    dense schur(const std::vector<const element*>& current, const shape_values& walls) const {
        dense S = walls.hessian;
        for (std::size_t c = 0; c < current.size(); ++c)
            add_block(c, current[c]->S, S);
        return S;
    }

    void count_pivots(const vector& d, long& zero, long& negative) const {
        condensers_.front().count_pivots(d, zero, negative);
    }

    /// roundoff_force of the state, as simulate_tessellation's scene computes it: the largest
    /// absolute row sum of the assembled Hessian over the coordinates relaxed (every grain, the
    /// free vertices) times the spacing of doubles at the largest of those coordinates (the
    /// tessellation's frame: a voxel's grains at its origin).
    T roundoff_floor(const std::vector<const element*>& current, const shape_values& walls,
                     const vector& xs) const {
        using std::nextafter;
        const auto& mesh = shape_.first.boundary().mesh();
        vector vertex_rows = vector::Zero(free_dof_); // the free vertices' rows
        if (free_dof_ > 0)
            vertex_rows = walls.hessian.cwiseAbs().rowwise().sum();
        T rows = 0, m = free_dof_ > 0 ? T(xs.cwiseAbs().maxCoeff()) : T(0);
        for (std::size_t c = 0; c < current.size(); ++c) {
            const element& e = *current[c];
            const Eigen::Index ng = e.hgg.rows();
            const auto& vs = mesh.cells[c].vertices;
            std::array<int, 1 << D> slot;
            for (int k = 0; k < (1 << D); ++k)
                slot[std::size_t(k)] = free_slot_[std::size_t(vs[std::size_t(k)])];
            const vec<D, T> origin = mesh.vertex[std::size_t(vs[0])];
            for (Eigen::Index i = 0; i < ng; ++i) {
                T sum = e.hgg.row(i).cwiseAbs().sum();
                for (int k = 0; k < (1 << D); ++k)
                    if (slot[std::size_t(k)] >= 0)
                        sum += e.hgw.row(i).segment(D * k, D).cwiseAbs().sum();
                rows = std::max(rows, sum);
                m = std::max(m, T(std::abs(e.state[i] + origin[int(i % D)])));
            }
            for (int k = 0; k < (1 << D); ++k) {
                const int f = slot[std::size_t(k)];
                if (f < 0)
                    continue;
                for (int a = 0; a < D; ++a) {
                    T sum = ng > 0 ? T(e.hgw.col(D * k + a).cwiseAbs().sum()) : T(0);
                    for (int l = 0; l < (1 << D); ++l)
                        if (slot[std::size_t(l)] >= 0)
                            sum += e.hww.row(D * k + a).segment(D * l, D).cwiseAbs().sum();
                    vertex_rows[D * f + a] += sum;
                }
            }
        }
        if (free_dof_ > 0)
            rows = std::max(rows, T(vertex_rows.maxCoeff()));
        return rows * (nextafter(m, std::numeric_limits<T>::infinity()) - m);
    }

    /// Newton's method on grains and free vertices from the library states (see the file
    /// comment) with the damped Newton's trust region: each step solves (H + mu I) d = -g by
    /// the elimination (every voxel's grain block H_gg + mu I factorised, the free vertices'
    /// Schur complement S(mu) + mu I), and is kept when the energy falls (or, within its
    /// round-off, the max force does); mu shrinks after a kept step and grows after a refused
    /// one, from 1e-10 of H's largest diagonal entry (the damped Newton's least damping). On
    /// return current, xs, walls and g hold the state reached, out its forces, steps and why it
    /// stopped.
    void relax(const std::vector<int>& assign, std::vector<const element*>& current,
               std::vector<std::optional<element>>& owned, vector& xs, shape_values& walls,
               vector& g, condensed_result<D, T>& out, long max_iterations) {
        const std::size_t cells = assign.size();
        const T tol = set_.relax.force_tol;
        const minimize::newton_params<T> np;
        auto energy_of = [&](const std::vector<const element*>& at, const shape_values& w) {
            T u = w.energy;
            for (const auto* e : at)
                u += e->energy;
            return u;
        };
        T energy = energy_of(current, walls);
        T mu = 0, lowest = out.max_force;
        int stalled = 0; // iterations without a new lowest max force
        while (!(out.max_force <= tol)) {
            if (out.iterations >= max_iterations) {
                char text[96];
                std::snprintf(text, sizeof text, " Newton steps (max force %.3g, floor %.3g)",
                              double(out.max_force), double(roundoff_floor(current, walls, xs)));
                out.failure = "no convergence in " + std::to_string(max_iterations) + text;
                return;
            }
            T scale = free_dof_ > 0 ? T(walls.hessian.diagonal().cwiseAbs().maxCoeff()) : T(0);
            for (const auto* e : current)
                scale = std::max(
                    {scale, e->hgg.size() > 0 ? T(e->hgg.diagonal().cwiseAbs().maxCoeff()) : T(0),
                     T(e->hww.diagonal().cwiseAbs().maxCoeff())});
            const T mu_min = np.min_damping * (scale > T(0) ? scale : T(1));
            mu = std::max(mu, mu_min);
            bool kept = false;
            for (int tries = 0; tries < np.max_retries && !kept; ++tries) {
                // The elimination of (H + mu I) d = -g.
                std::vector<Eigen::LDLT<dense>> blocks(cells);
                std::vector<vector> d0(cells);
                std::vector<dense> lw(cells);
                vector r = g;
                dense S = free_dof_ > 0 ? dense(walls.hessian) : dense(0, 0);
                S.diagonal().array() += mu;
                bool definite = true;
                for (std::size_t c = 0; c < cells && definite; ++c) {
                    const element& e = *current[c];
                    const Eigen::Index ng = e.hgg.rows();
                    dense hm = e.hgg;
                    hm.diagonal().array() += mu;
                    blocks[c].compute(hm);
                    long zero = 0, negative = 0;
                    count_pivots(blocks[c].vectorD(), zero, negative);
                    definite = zero == 0 && negative == 0;
                    d0[c] = ng > 0 ? vector(-blocks[c].solve(e.gradient.head(ng))) : vector(0);
                    if (free_dof_ == 0)
                        continue;
                    Eigen::Matrix<T, W, W> sc = e.hww;
                    if (ng > 0) {
                        lw[c] = blocks[c].solve(e.hgw);
                        sc -= e.hgw.transpose() * lw[c];
                        const Eigen::Matrix<T, W, 1> q = e.hgw.transpose() * d0[c];
                        scatter(c, q, r);
                    }
                    add_block(c, sc, S);
                }
                vector dv = vector::Zero(free_dof_);
                if (definite && free_dof_ > 0) {
                    S = (S + S.transpose()).eval() / T(2);
                    Eigen::LDLT<dense> ldlt(S);
                    long zero = 0, negative = 0;
                    count_pivots(ldlt.vectorD(), zero, negative);
                    definite = zero == 0 && negative == 0;
                    dv = -ldlt.solve(r);
                }
                if (!definite) {
                    mu *= 4;
                    continue;
                }
                T step = free_dof_ > 0 ? dv.cwiseAbs().maxCoeff() : T(0);
                std::vector<vector> dx(cells);
                for (std::size_t c = 0; c < cells; ++c) {
                    const Eigen::Matrix<T, W, 1> dw = gather(c, dv);
                    if (d0[c].size() == 0 || (dw.isZero(0) && current[c]->max_grain_force <= tol))
                        continue;
                    dx[c] = d0[c];
                    if (!dw.isZero(0))
                        dx[c] -= lw[c] * dw;
                    step = std::max(step, dx[c].cwiseAbs().maxCoeff());
                }
                // As damped Newton: no coordinate moves by more than max_step in one step.
                const T f = step > np.max_step ? np.max_step / step : T(1);
                std::vector<const element*> trial = current;
                std::vector<std::optional<element>> made(cells);
                for (std::size_t c = 0; c < cells; ++c) {
                    const Eigen::Matrix<T, W, 1> dw = f * gather(c, dv);
                    if (dx[c].size() == 0 && dw.isZero(0))
                        continue;
                    vector y = current[c]->state;
                    if (dx[c].size() > 0)
                        y.head(dx[c].size()) += f * dx[c];
                    y.tail(W) += dw;
                    made[c] = condensers_[std::size_t(assign[c])].blocks(y);
                    trial[c] = &*made[c];
                    ++out.evaluations;
                }
                const vector xt = xs + f * dv;
                shape_values wt = free_dof_ > 0 ? shape_at(xt, false) : walls;
                vector gt;
                const T ft = residual(trial, wt, gt);
                const T et = energy_of(trial, wt);
                const T noise = np.energy_noise * std::max(std::abs(energy), std::abs(et));
                if (et < energy - noise || (et <= energy + noise && ft < out.max_force)) {
                    kept = true;
                    for (std::size_t c = 0; c < cells; ++c)
                        if (made[c]) {
                            owned[c] = std::move(made[c]);
                            current[c] = &*owned[c];
                        }
                    xs = xt;
                    walls = std::move(wt);
                    walls.hessian = shape_.first.dense_hessian(xs);
                    g = std::move(gt);
                    energy = et;
                    out.max_force = ft;
                    mu = std::max(mu / 3, mu_min);
                } else {
                    mu *= 4;
                }
            }
            ++out.iterations;
            stalled = out.max_force < T(0.9) * lowest ? 0 : stalled + 1;
            lowest = std::min(lowest, out.max_force);
            if ((!kept || stalled >= 3) && out.max_force <= roundoff_floor(current, walls, xs)) {
                out.force_floor = roundoff_floor(current, walls, xs);
                break; // the criterion of simulate_tessellation (relaxed_within_floor)
            }
            if (!kept) {
                char text[64];
                std::snprintf(text, sizeof text, "%.3g", double(out.max_force));
                out.failure =
                    std::string("no step lowered the energy or the max force (") + text + ")";
                return;
            }
        }
        out.converged = true;
    }

    std::vector<voxel_packing<D, T>> library_;
    int n_;
    tessellation_settings<T> set_;
    std::pair<shape_scene, vector> shape_;
    vector shape_reference_; ///< the free vertices at the corners
    shape_values shape_at_reference_;
    std::vector<voxel_condenser<D, T>> condensers_;
    std::vector<element> reference_;
    std::vector<int> free_slot_; ///< vertex -> free vertex slot, -1 if held
    Eigen::Index free_dof_ = 0;
};

} // namespace granvox
