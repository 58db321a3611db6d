/// @file wall_term.hpp  The grain-wall energy term (paper Eq. (2)): each grain against the plane of
/// each facet of its own voxel,
///   U_gw = sum_cells sum_{i in cell} sum_{facets f of cell} w_f U(1 - d_if / sigma_i),  d_if <
///   sigma_i,
/// with U the scene's pair potential, sigma_i the grain's radius and d_if = (x_i - p_f0) . n_f the
/// signed distance from the grain centre to the facet's plane along its inward unit normal n_f.
/// Forms (wall_form): `per_triangle`, the paper's, w_f = 1 on each of the 12 triangles, so a flat
/// face pushes through both of its triangles (twice the stiffness of one plane); `per_face`,
/// w_f = 1 / (facets of its face), one plane's worth per flat face. In 2D a face is one segment and
/// the two coincide. The distance is signed, not the paper's |d|: a grain that has crossed a plane
/// is pushed back in, never out (docs/PHYSICS.md, section 2).
#pragma once

#include <array>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "granvox/boundary/wall_mesh.hpp"
#include "granvox/core/enum_names.hpp"
#include "granvox/energy/contact.hpp"
#include "granvox/energy/local_term.hpp"
#include "granvox/energy/view.hpp"
#include "granvox/potential/pair_potential.hpp"

namespace granvox {

/// One grain against one facet: points (grain, p_0 .. p_{D-1}), coordinates q (D (D + 1)).
/// Writes u and the gradient g; the signed distance and unit normal in *d_out, *n_out.
/// Templated on the scalar for the forward-mode Hessian (energy/local_term.hpp).
template <int D, class S, class Potential, class R>
void grain_facet_gradient(const Potential& pot, const Eigen::Matrix<S, D*(D + 1), 1>& q, R radius,
                          R weight, S& u, Eigen::Matrix<S, D*(D + 1), 1>& g) {
    using std::sqrt;
    using V = Eigen::Matrix<S, D, 1>;
    const V x = q.template segment<D>(0), p0 = q.template segment<D>(D);
    Eigen::Matrix<S, D, D> p;
    for (int k = 0; k < D; ++k)
        p.col(k) = q.template segment<D>(D + D * k);
    const V m = facet_normal<D, S>(p);
    const S mn = sqrt(m.squaredNorm());
    const V n = m / mn;
    const V w = x - p0;
    const S d = w.dot(n);
    g.setZero();
    u = S(0);
    if (!(d < S(radius)))
        return;
    const S delta = S(1) - d / S(radius);
    u = S(weight) * pot.value(delta);
    const S ud = -S(weight) * pot.d1(delta) / S(radius); // dU/dd
    const V q_perp = (w - d * n) / mn;                   // (I - n n^T) w / |m|
    g.template segment<D>(0) = ud * n;
    V gsum = ud * n; // the vertex gradients sum to minus the grain's
    if constexpr (D == 2) {
        const V g1 = ud * V(q_perp[1], -q_perp[0]); // J^T q, m = J (p1 - p0)
        g.template segment<D>(2 * D) = g1;
        gsum += g1;
    } else {
        const V e1 = p.col(1) - p0, e2 = p.col(2) - p0;
        const V g1 = ud * e2.cross(q_perp), g2 = ud * q_perp.cross(e1);
        g.template segment<D>(2 * D) = g1;
        g.template segment<D>(3 * D) = g2;
        gsum += g1 + g2;
    }
    g.template segment<D>(D) = -gsum;
}

/// The Hessian of grain_facet_gradient's energy in closed form (and its gradient in *g_out). In
/// the coordinates u = (w, e_1 .. e_{D-1}), w = x - p_0, e_k = p_k - p_0, the facet normal m(e)
/// is linear (2D) or bilinear (3D) with J = dm/de, mu = |m|, n = m / mu, d = w . n,
/// q_perp = (w - d n) / mu and P = I - n n^T:
///   grad_u d = (n, J^T q_perp),  d2d/dw2 = 0,  d2d/dw de = P J / mu,
///   d2d/de2 = B(q_perp) - J^T (d P / mu + n q_perp^T + q_perp n^T) J / mu,
/// with B(v) = sum_c v_c d2m_c/de2 (zero in 2D; in 3D the e_1-e_2 block is -[v]_x). Then
/// H_u = U_dd grad_u d grad_u d^T + U_d d2d/du2 and H_q = T^T H_u T for the linear map T: q -> u
/// (docs/PHYSICS.md, section 2). Exactly symmetric, and cheaper than forward-mode
/// differentiation of the gradient, which the tests compare it with.
template <int D, class T, class Potential, class R>
Eigen::Matrix<T, D*(D + 1), D*(D + 1)>
grain_facet_hessian(const Potential& pot, const Eigen::Matrix<T, D*(D + 1), 1>& q, R radius,
                    R weight, Eigen::Matrix<T, D*(D + 1), 1>* g_out = nullptr) {
    constexpr int Q = D * (D + 1), U = D * D, E = D * (D - 1);
    using V = Eigen::Matrix<T, D, 1>;
    using M = Eigen::Matrix<T, D, D>;
    const V x = q.template segment<D>(0), p0 = q.template segment<D>(D);
    M p;
    for (int k = 0; k < D; ++k)
        p.col(k) = q.template segment<D>(D + D * k);
    const V m = facet_normal<D, T>(p);
    const T mu = m.norm();
    const V n = m / mu, w = x - p0;
    const T d = w.dot(n), r = T(radius);
    Eigen::Matrix<T, Q, Q> hq = Eigen::Matrix<T, Q, Q>::Zero();
    if (g_out)
        g_out->setZero();
    if (!(d < r))
        return hq;
    const T delta = T(1) - d / r;
    const T ud = -T(weight) * pot.d1(delta) / r, udd = T(weight) * pot.d2(delta) / (r * r);
    const V qp = (w - d * n) / mu;
    Eigen::Matrix<T, D, E> J; // dm/de
    if constexpr (D == 2) {
        J << T(0), T(-1), T(1), T(0); // m = (-e_y, e_x)
    } else {
        auto skew = [](const V& v) {
            M s;
            s << T(0), -v[2], v[1], v[2], T(0), -v[0], -v[1], v[0], T(0);
            return s;
        };
        J << -skew(p.col(2) - p0), skew(p.col(1) - p0); // m = e_1 x e_2
    }
    Eigen::Matrix<T, U, 1> gu;
    gu << n, J.transpose() * qp;
    const M P = M::Identity() - n * n.transpose();
    Eigen::Matrix<T, U, U> hd = Eigen::Matrix<T, U, U>::Zero(); // d2d/du2
    hd.template block<D, E>(0, D) = P * J / mu;
    hd.template block<E, D>(D, 0) = hd.template block<D, E>(0, D).transpose();
    const M inner = d * P / mu + n * qp.transpose() + qp * n.transpose();
    Eigen::Block<Eigen::Matrix<T, U, U>, E, E> ee = hd.template block<E, E>(D, D);
    ee = -J.transpose() * inner * J / mu;
    if constexpr (D == 3) {
        const M b = (M() << T(0), -qp[2], qp[1], qp[2], T(0), -qp[0], -qp[1], qp[0], T(0))
                        .finished(); // [q_perp]_x
        ee.template block<3, 3>(0, 3) -= b;
        ee.template block<3, 3>(3, 0) += b;
    }
    Eigen::Matrix<T, U, U> hu = udd * gu * gu.transpose() + ud * hd;
    hu = (hu + hu.transpose()).eval() / T(2); // symmetric to the last bit, as H_q below
    // T^T H_u T by blocks: u-block 0 is the grain's (x), block k the point p_k's, and p_0 moves
    // every u-block by minus its displacement, so its rows and columns are minus the others' sums.
    auto at = [](int b) { return b == 0 ? 0 : D * (b + 1); }; // q offset of u-block b
    for (int a = 0; a < D; ++a)
        for (int b = 0; b < D; ++b)
            hq.template block<D, D>(at(a), at(b)) = hu.template block<D, D>(D * a, D * b);
    M corner = M::Zero();
    for (int b = 0; b < D; ++b) {
        M column = M::Zero();
        for (int a = 0; a < D; ++a)
            column += hu.template block<D, D>(D * a, D * b);
        hq.template block<D, D>(D, at(b)) = -column;
        hq.template block<D, D>(at(b), D) = -column.transpose();
        corner += column;
    }
    hq.template block<D, D>(D, D) = (corner + corner.transpose()) / T(2);
    if (g_out) {
        V sum = V::Zero();
        for (int b = 0; b < D; ++b) {
            g_out->template segment<D>(at(b)) = ud * gu.template segment<D>(D * b);
            sum += gu.template segment<D>(D * b);
        }
        g_out->template segment<D>(D) = -ud * sum;
    }
    return hq;
}

/// The grain-wall term over a scene_view of a walled boundary (boundary.mesh(),
/// boundary.form()). Counts in the stress (it is the grains' push on the walls).
template <int D, class T, class Potential>
class wall_term {
  public:
    static constexpr bool material = true;
    /// Moving or turning the grains alone changes their distances to the walls.
    static constexpr bool translation_invariant = false;
    static constexpr bool rotation_invariant = false;
    static constexpr bool contact_term = true;
    static constexpr int P = D + 1; ///< points of an element: the grain and the facet
    static constexpr int Q = D * P; ///< their coordinates
    using local_vector = Eigen::Matrix<T, Q, 1>;
    using local_matrix = Eigen::Matrix<T, Q, Q>;

    explicit wall_term(Potential pot = {}) : pot_(pot) {}

    /// U, and adds dU/dx to g (state vector).
    template <class View, class G>
    T energy_gradient(const View& v, G& g) {
        refresh(v);
        T u = 0;
        for_each_overlap(v, [&](const hit& h) {
            const facet_data& fd = facets_[std::size_t(h.f)];
            u += fd.weight * pot_.value(h.delta);
            const T r = v.grains.radius[h.i];
            const T ud = -fd.weight * pot_.d1(h.delta) / r;
            g.template segment<D>(D * h.i) += ud * h.n;
            if (fd.any_free) { // the facet's vertices feel the reaction
                local_vector q, lg;
                T lu;
                pack(v, h, q);
                grain_facet_gradient<D>(pot_, q, r, fd.weight, lu, lg);
                const auto dofs = dofs_of(v, h);
                for (int k = 1; k < P; ++k)
                    if (dofs[k] >= 0)
                        g.template segment<D>(dofs[k]) += lg.template segment<D>(D * k);
            }
        });
        return u;
    }

    template <class View>
    T energy(const View& v) {
        refresh(v);
        T u = 0;
        for_each_overlap(
            v, [&](const hit& h) { u += facets_[std::size_t(h.f)].weight * pot_.value(h.delta); });
        return u;
    }

    template <class View, class Sink>
    void add_hessian(const View& v, Sink& t) {
        refresh(v);
        for_each_overlap(v, [&](const hit& h) {
            const facet_data& fd = facets_[std::size_t(h.f)];
            if (!fd.any_free) { // d is linear in x: U_dd n n^T on the grain alone
                const T r = v.grains.radius[h.i];
                const mat<D, T> K =
                    (fd.weight * pot_.d2(h.delta) / (r * r)) * (fd.n * fd.n.transpose());
                for (int a = 0; a < D; ++a)
                    for (int c = 0; c < D; ++c)
                        t.emplace_back(D * h.i + a, D * h.i + c, K(a, c));
                return;
            }
            local_vector q, lg;
            const local_matrix e = element(v, h, q, lg);
            local::add_hessian<D, T>(dofs_of(v, h), e, t);
        });
    }

    template <class View>
    void add_strain_gradient(const View& v, mat<D, T>& out) {
        refresh(v);
        for_each_overlap(v, [&](const hit& h) {
            local_vector q, lg;
            T lu;
            pack(v, h, q);
            grain_facet_gradient<D>(pot_, q, v.grains.radius[h.i], facets_[std::size_t(h.f)].weight,
                                    lu, lg);
            local::add_strain_gradient<D>(points(q), lg, out);
        });
    }

    template <class View, class M>
    void add_strain_hessian(const View& v, M& out) {
        refresh(v);
        for_each_overlap(v, [&](const hit& h) {
            local_vector q, lg;
            const local_matrix e = element(v, h, q, lg);
            local::add_strain_hessian<D>(points(q), e, out);
        });
    }

    template <class View, class M>
    void add_mixed_hessian(const View& v, M& xi) {
        refresh(v);
        for_each_overlap(v, [&](const hit& h) {
            local_vector q, lg;
            const local_matrix e = element(v, h, q, lg);
            local::add_mixed_hessian<D>(dofs_of(v, h), points(q), lg, e, xi);
        });
    }

    /// One contact per (grain, face) with an overlapping facet: partner j = -1, face set, r the
    /// vector from the grain centre to its foot on the plane (-d n), overlap the largest of its
    /// facets'.
    template <class View>
    void add_contacts(const View& v, std::vector<contact<D, T>>& out) {
        refresh(v);
        const std::size_t first = out.size();
        for_each_overlap(v, [&](const hit& h) {
            const int face = v.boundary.mesh().facets[std::size_t(h.f)].face;
            for (std::size_t k = first; k < out.size(); ++k)
                if (out[k].i == h.i && out[k].face == face) {
                    if (h.delta > out[k].overlap) {
                        out[k].overlap = h.delta;
                        out[k].r = -h.d * h.n;
                    }
                    return;
                }
            out.push_back(
                {h.i, -1, Eigen::Matrix<int, D, 1>::Zero(), vec<D, T>(-h.d * h.n), h.delta, face});
        });
    }

    const Potential& potential() const { return pot_; }

  private:
    /// A grain i within reach of a facet f of its cell: the facet's vertices ordered into the
    /// cell, its unit normal into the cell, the signed distance d and delta = 1 - d / sigma_i.
    struct hit {
        int i, f;
        std::array<int, D> v;
        vec<D, T> n;
        T d, delta;
    };

    /// Per facet, as oriented in the mesh (into the first cell that lists it unflipped).
    struct facet_data {
        vec<D, T> p0, n;
        T weight = 1;
        bool any_free = false;
    };

    /// Unit normals, anchors and weights of every facet at the current vertex positions.
    template <class View>
    void refresh(const View& v) {
        const auto& mesh = v.boundary.mesh();
        facets_.resize(mesh.facets.size());
        per_face_.assign(std::size_t(mesh.faces()), 0);
        for (const auto& f : mesh.facets)
            ++per_face_[std::size_t(f.face)];
        for (std::size_t k = 0; k < mesh.facets.size(); ++k) {
            const auto& f = mesh.facets[k];
            Eigen::Matrix<T, D, D> p;
            bool any_free = false;
            for (int c = 0; c < D; ++c) {
                p.col(c) = v.vertices.col(f.v[std::size_t(c)]);
                any_free |= v.vertex_dof[std::size_t(f.v[std::size_t(c)])] >= 0;
            }
            facet_data& fd = facets_[k];
            fd.p0 = p.col(0);
            fd.n = facet_normal<D, T>(p).normalized();
            fd.weight = v.boundary.form() == wall_form::per_face
                            ? T(1) / T(per_face_[std::size_t(f.face)])
                            : T(1);
            fd.any_free = any_free;
        }
    }

    /// Calls f(hit) for every grain i and facet of its cell with d < sigma_i.
    template <class View, class F>
    void for_each_overlap(const View& v, F&& fn) const {
        const auto& mesh = v.boundary.mesh();
        const int n = int(v.grains.x.cols());
        for (const auto& cell : mesh.cells) {
            const int end = cell.grain_end < 0 ? n : cell.grain_end;
            for (int i = cell.grain_begin; i < end; ++i) {
                const vec<D, T> x = v.grains.x.col(i);
                const T r = v.grains.radius[i];
                for (std::size_t k = 0; k < cell.facets.size(); ++k) {
                    const int f = cell.facets[k];
                    const facet_data& fd = facets_[std::size_t(f)];
                    const T sign = cell.flipped[k] ? T(-1) : T(1);
                    const T d = sign * (x - fd.p0).dot(fd.n);
                    if (d < r)
                        fn(hit{i, f, mesh.inward(cell, k), vec<D, T>(sign * fd.n), d,
                               T(1) - d / r});
                }
            }
        }
    }

    template <class View>
    void pack(const View& v, const hit& h, local_vector& q) const {
        q.template segment<D>(0) = v.grains.x.col(h.i);
        for (int k = 0; k < D; ++k)
            q.template segment<D>(D + D * k) = v.vertices.col(h.v[std::size_t(k)]);
    }

    template <class View>
    std::array<int, P> dofs_of(const View& v, const hit& h) const {
        std::array<int, P> d{};
        d[0] = D * h.i;
        for (int k = 0; k < D; ++k)
            d[std::size_t(k) + 1] = v.vertex_dof[std::size_t(h.v[std::size_t(k)])];
        return d;
    }

    static Eigen::Matrix<T, D, P> points(const local_vector& q) {
        return Eigen::Map<const Eigen::Matrix<T, D, P>>(q.data());
    }

    /// The element's coordinates q, gradient g and Hessian (grain_facet_hessian).
    template <class View>
    local_matrix element(const View& v, const hit& h, local_vector& q, local_vector& g) const {
        pack(v, h, q);
        return grain_facet_hessian<D, T>(pot_, q, v.grains.radius[h.i],
                                         facets_[std::size_t(h.f)].weight, &g);
    }

    Potential pot_;
    std::vector<facet_data> facets_;
    std::vector<int> per_face_;
};

} // namespace granvox
