/// @file shape_term.hpp  The shape energy of flexible walls (paper Eq. (3)),
///   U_w = eps_v/2 sum_cells (v/v0 - 1)^2 + eps_a sum_facets (a/a0 - 1)^2
///       + eps_l sum_springs (l/l0 - 1)^2 + eps_theta sum_hinges b(theta),
/// over cell volumes (2D: areas), facet areas (2D: segment lengths), the edges that carry a spring
/// and the hinges. The term carries its strengths, springs and rest values (wall_shape,
/// boundary/wall_shape.hpp: by default those of the mesh as built, with the FLEX construction's
/// springs). Bending b(theta): a 3D hinge is the signed dihedral angle between the
/// two triangles of a face, 0 for a flat face, where the paper's (theta/theta0 - 1)^2 is undefined:
/// granvox uses b = (theta - theta0)^2 (radians) for dihedral hinges. A 2D hinge is the angle at a
/// vertex between its two segments, never 0 in a cell, with the paper's b = (theta/theta0 - 1)^2.
/// The shape energy holds the walls together; it is not part of the stress of the grains
/// (material = false): see energy/term.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>

#include "granvox/boundary/wall_mesh.hpp"
#include "granvox/boundary/wall_shape.hpp"
#include "granvox/energy/contact.hpp"
#include "granvox/energy/local_term.hpp"
#include "granvox/energy/view.hpp"

namespace granvox {

namespace shape {

/// Edge spring k (l/l0 - 1)^2 on points (a, b).
template <int D, class S, class R>
void edge_gradient(const Eigen::Matrix<S, 2 * D, 1>& q, R l0, R k, S& u,
                   Eigen::Matrix<S, 2 * D, 1>& g) {
    using std::sqrt;
    const Eigen::Matrix<S, D, 1> e = q.template segment<D>(D) - q.template segment<D>(0);
    const S l = sqrt(e.squaredNorm());
    const S s = l / S(l0) - S(1);
    u = S(k) * s * s;
    const Eigen::Matrix<S, D, 1> gb = (S(2) * S(k) * s / (S(l0) * l)) * e;
    g.template segment<D>(0) = -gb;
    g.template segment<D>(D) = gb;
}

/// Facet area term k (a/a0 - 1)^2 on the D points of a facet (3D: a = |m|/2; 2D: a = length).
template <int D, class S, class R>
void area_gradient(const Eigen::Matrix<S, D * D, 1>& q, R a0, R k, S& u,
                   Eigen::Matrix<S, D * D, 1>& g) {
    using std::sqrt;
    using V = Eigen::Matrix<S, D, 1>;
    if constexpr (D == 2) {
        edge_gradient<2, S, R>(q, a0, k, u, g);
    } else {
        const V p0 = q.template segment<3>(0), e1 = q.template segment<3>(3) - p0,
                e2 = q.template segment<3>(6) - p0;
        const V m = e1.cross(e2);
        const S mn = sqrt(m.squaredNorm());
        const S a = mn / S(2);
        const S s = a / S(a0) - S(1);
        u = S(k) * s * s;
        const S ua = S(2) * S(k) * s / S(a0); // dU/da
        const V n = m / mn;
        const V g1 = (ua / S(2)) * e2.cross(n), g2 = (ua / S(2)) * n.cross(e1);
        g.template segment<3>(3) = g1;
        g.template segment<3>(6) = g2;
        g.template segment<3>(0) = -(g1 + g2);
    }
}

/// Bending energy k b(theta) of one hinge (see the file comment for b).
template <int D, class S, class R>
void hinge_gradient(const Eigen::Matrix<S, D*(D + 1), 1>& q, R theta0, R k, S& u,
                    Eigen::Matrix<S, D*(D + 1), 1>& g) {
    Eigen::Matrix<S, D*(D + 1), 1> dth;
    const S th = hinge_angle<D, S>(q, dth);
    if constexpr (D == 3) {
        const S s = th - S(theta0);
        u = S(k) * s * s;
        g = (S(2) * S(k) * s) * dth;
    } else {
        const S s = th / S(theta0) - S(1);
        u = S(k) * s * s;
        g = (S(2) * S(k) * s / S(theta0)) * dth;
    }
}

/// Volume term k/2 (v/v0 - 1)^2 of a cell (a voxel: 2^D vertices): q holds the cell's vertices
/// (local order), `facets` its facets in local vertex indices.
template <int D, class S, class R>
void volume_gradient(const Eigen::Matrix<S, D*(1 << D), 1>& q,
                     const std::vector<std::array<int, D>>& facets, R v0, R k, S& u,
                     Eigen::Matrix<S, D*(1 << D), 1>& g) {
    using V = Eigen::Matrix<S, D, 1>;
    g.setZero();
    S v = S(0);
    for (const auto& f : facets) { // the enclosed volume's one formula (wall_mesh.hpp)
        std::array<V, D> p, dp;
        for (std::size_t j = 0; j < std::size_t(D); ++j) {
            p[j] = q.template segment<D>(D * f[j]);
            dp[j] = V::Zero();
        }
        v += facet_volume<D, S>(p, &dp);
        for (std::size_t j = 0; j < std::size_t(D); ++j)
            g.template segment<D>(D * f[j]) += dp[j];
    }
    const S s = v / S(v0) - S(1);
    u = S(k) / S(2) * s * s;
    g *= S(k) * s / S(v0);
}

} // namespace shape

/// The shape term over a scene_view of a flexible boundary (its mesh and vertex positions), with
/// the rest shape it carries.
template <int D, class T>
class shape_term {
  public:
    /// The rest shape of `mesh` as built, FLEX springs with diagonals off the faces of `plane`.
    explicit shape_term(const wall_mesh<D, T>& mesh, voxel_plane plane = voxel_plane::xy)
        : shape_(wall_shape<D, T>::flex(mesh, plane)) {}
    explicit shape_term(wall_shape<D, T> shape) : shape_(std::move(shape)) {}

    /// The strengths, springs and rest values.
    const wall_shape<D, T>& shape() const { return shape_; }
    wall_shape<D, T>& shape() { return shape_; }
    /// A change of the unit of length by f: the rest lengths, areas and volumes.
    void dilate(T f) { shape_.dilate(f); }

    static constexpr bool material = false;
    /// The shape energy sees the vertices only.
    static constexpr bool translation_invariant = true;
    static constexpr bool rotation_invariant = true;
    static constexpr bool contact_term = false;

    template <class View, class G>
    T energy_gradient(const View& v, G& g) {
        T u = 0;
        for_each_element(v, [&](auto& q, const auto& dofs, auto&& grad) {
            using vector = std::decay_t<decltype(q)>;
            T ue;
            vector ge(q.size());
            grad(q, ue, ge);
            u += ue;
            local::add_gradient<D>(dofs, ge, g);
        });
        return u;
    }

    template <class View>
    T energy(const View& v) {
        T u = 0;
        for_each_element(v, [&](auto& q, const auto&, auto&& grad) {
            std::decay_t<decltype(q)> ge(q.size());
            T ue;
            grad(q, ue, ge);
            u += ue;
        });
        return u;
    }

    template <class View, class Sink>
    void add_hessian(const View& v, Sink& t) {
        for_each_element(v, [&](auto& q, const auto& dofs, auto&& grad) {
            local::add_hessian<D, T>(dofs, hessian(q, grad), t);
        });
    }

    template <class View>
    void add_strain_gradient(const View& v, mat<D, T>& out) {
        for_each_element(v, [&](auto& q, const auto&, auto&& grad) {
            std::decay_t<decltype(q)> ge(q.size());
            T ue;
            grad(q, ue, ge);
            local::add_strain_gradient<D>(points(q), ge, out);
        });
    }

    template <class View, class M>
    void add_strain_hessian(const View& v, M& out) {
        for_each_element(v, [&](auto& q, const auto&, auto&& grad) {
            local::add_strain_hessian<D>(points(q), hessian(q, grad), out);
        });
    }

    template <class View, class M>
    void add_mixed_hessian(const View& v, M& xi) {
        for_each_element(v, [&](auto& q, const auto& dofs, auto&& grad) {
            std::decay_t<decltype(q)> ge(q.size());
            const auto h = hessian(q, grad, &ge);
            local::add_mixed_hessian<D>(dofs, points(q), ge, h, xi);
        });
    }

    template <class View>
    void add_contacts(const View&, std::vector<contact<D, T>>&) {}

  private:
    wall_shape<D, T> shape_;

    template <class Q>
    static auto points(const Q& q) {
        return Eigen::Map<const Eigen::Matrix<T, D, Eigen::Dynamic>>(q.data(), D, q.size() / D);
    }

    /// Forward-mode Hessian of an element's gradient function.
    template <class Q, class Grad>
    static auto hessian(const Q& q, Grad&& grad, Q* g = nullptr) {
        constexpr int N = Q::RowsAtCompileTime;
        return local::jacobian<N, T>(
            q,
            [&](const auto& qa, auto& ga) {
                typename std::decay_t<decltype(qa)>::Scalar ua;
                grad(qa, ua, ga);
            },
            g);
    }

    /// Calls f(q, dofs, grad) for every element with a non-zero strength: q its coordinates,
    /// dofs its points' dof indices, grad(q, u, g) its energy and gradient in any scalar.
    template <class View, class F>
    void for_each_element(const View& v, F&& f) const {
        const auto& m = v.boundary.mesh();
        const auto& s = shape_;
        if (s.spring.size() != m.edges.size() || s.rest_length.size() != m.edges.size() ||
            s.rest_area.size() != m.facets.size() || s.rest_angle.size() != m.hinges.size() ||
            s.rest_volume.size() != m.cells.size())
            throw std::invalid_argument("shape_term: the rest shape is not the one of the walls' "
                                        "mesh (wall_shape::flex of another mesh?)");
        auto gather = [&](auto& q, auto& dofs, const int* idx, int n) {
            for (int k = 0; k < n; ++k) {
                q.template segment<D>(D * k) = v.vertices.col(idx[k]);
                dofs[std::size_t(k)] = v.vertex_dof[std::size_t(idx[k])];
            }
        };
        if (s.length != T(0))
            for (std::size_t k = 0; k < m.edges.size(); ++k) {
                if (!s.spring[k])
                    continue;
                const int idx[2] = {m.edges[k].a, m.edges[k].b};
                Eigen::Matrix<T, 2 * D, 1> q;
                std::array<int, 2> dofs;
                gather(q, dofs, idx, 2);
                const T l0 = s.rest_length[k], eps = s.length;
                f(q, dofs, [l0, eps](const auto& qa, auto& ua, auto& ga) {
                    shape::edge_gradient<D>(qa, l0, eps, ua, ga);
                });
            }
        if (s.area != T(0))
            for (std::size_t k = 0; k < m.facets.size(); ++k) {
                Eigen::Matrix<T, D * D, 1> q;
                std::array<int, D> dofs;
                gather(q, dofs, m.facets[k].v.data(), D);
                const T a0 = s.rest_area[k], eps = s.area;
                f(q, dofs, [a0, eps](const auto& qa, auto& ua, auto& ga) {
                    shape::area_gradient<D>(qa, a0, eps, ua, ga);
                });
            }
        if (s.bending != T(0))
            for (std::size_t k = 0; k < m.hinges.size(); ++k) {
                const auto& h = m.hinges[k];
                const int idx[4] = {h.a, h.b, h.c, h.d};
                Eigen::Matrix<T, D*(D + 1), 1> q;
                std::array<int, D + 1> dofs;
                gather(q, dofs, idx, D + 1);
                const T t0 = s.rest_angle[k], eps = s.bending;
                f(q, dofs, [t0, eps](const auto& qa, auto& ua, auto& ga) {
                    shape::hinge_gradient<D>(qa, t0, eps, ua, ga);
                });
            }
        if (s.volume != T(0))
            for (std::size_t c = 0; c < m.cells.size(); ++c) {
                const auto& cell = m.cells[c];
                constexpr int n = 1 << D;
                if (cell.vertices.size() != std::size_t(n))
                    throw std::logic_error(
                        "shape_term: the volume term needs cells of 2^D vertices");
                std::vector<std::array<int, D>> facets;
                for (std::size_t fi = 0; fi < cell.facets.size(); ++fi) {
                    const std::array<int, D> gf = m.inward(cell, fi);
                    std::array<int, D> lf;
                    for (int k = 0; k < D; ++k) {
                        const int gv = gf[std::size_t(k)];
                        lf[std::size_t(k)] =
                            int(std::find(cell.vertices.begin(), cell.vertices.end(), gv) -
                                cell.vertices.begin());
                    }
                    facets.push_back(lf);
                }
                Eigen::Matrix<T, D * n, 1> q;
                std::array<int, n> dofs;
                gather(q, dofs, cell.vertices.data(), n);
                const T v0 = s.rest_volume[c], eps = s.volume;
                f(q, dofs, [v0, eps, facets](const auto& qa, auto& ua, auto& ga) {
                    shape::volume_gradient<D>(qa, facets, v0, eps, ua, ga);
                });
            }
    }
};

} // namespace granvox
