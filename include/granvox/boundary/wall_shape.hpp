/// @file wall_shape.hpp  The rest shape of flexible walls: the strengths and rest values of their
/// shape energy (energy/shape_term.hpp, paper Eq. (3)) and the FLEX construction, with the hinge
/// angle they are measured by. The shape term's data (it carries one; scene/walled_scene.hpp's
/// rest_shape reads or sets a flexible scene's), below the energy terms.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "granvox/boundary/wall_mesh.hpp"

namespace granvox {

/// The hinge angle and its gradient. 3D, points (a, b, c, d): the dihedral angle about e = b - a
/// from the normal m1 = e x (c - a) of triangle (a, b, c) to m2 = (d - a) x e of (b, a, d),
/// theta = atan2((m1 x m2) . e / |e|, m1 . m2), 0 when flat. 2D, points (a, b, c): the angle at b
/// from b -> a to b -> c, counterclockwise.
template <int D, class S>
S hinge_angle(const Eigen::Matrix<S, D*(D + 1), 1>& q, Eigen::Matrix<S, D*(D + 1), 1>& dtheta) {
    using std::atan2, std::sqrt;
    using V = Eigen::Matrix<S, D, 1>;
    if constexpr (D == 2) {
        const V a = q.template segment<2>(0), b = q.template segment<2>(2),
                c = q.template segment<2>(4);
        const V u1 = a - b, u2 = c - b;
        const S th = atan2(u1[0] * u2[1] - u1[1] * u2[0], u1.dot(u2));
        // theta = angle(u2) - angle(u1), d angle(u)/du = J u / |u|^2 with J u = (-u_y, u_x).
        const V da = -V(-u1[1], u1[0]) / u1.squaredNorm();
        const V dc = V(-u2[1], u2[0]) / u2.squaredNorm();
        dtheta.template segment<2>(0) = da;
        dtheta.template segment<2>(4) = dc;
        dtheta.template segment<2>(2) = -(da + dc);
        return th;
    } else {
        const V a = q.template segment<3>(0), b = q.template segment<3>(3),
                c = q.template segment<3>(6), d = q.template segment<3>(9);
        const V e = b - a;
        const V m1 = e.cross(c - a), m2 = (d - a).cross(e);
        const S el = sqrt(e.squaredNorm());
        const S th = atan2(m1.cross(m2).dot(e) / el, m1.dot(m2));
        // Wings move the angle at 1 / (their height over the edge), along their normals; the edge
        // ends take the rest by translation and rotation invariance.
        const V dc = -(el / m1.squaredNorm()) * m1, dd = -(el / m2.squaredNorm()) * m2;
        const S ac = (c - a).dot(e) / (el * el), ad = (d - a).dot(e) / (el * el);
        dtheta.template segment<3>(6) = dc;
        dtheta.template segment<3>(9) = dd;
        dtheta.template segment<3>(0) = -(S(1) - ac) * dc - (S(1) - ad) * dd;
        dtheta.template segment<3>(3) = -ac * dc - ad * dd;
        return th;
    }
}

/// Strengths and rest values of the shape energy; rest values are filled from a mesh by
/// wall_shape::flex.
template <int D, class T>
struct wall_shape {
    T volume = 0, area = 0, length = 1,
      bending = D == 3 ? 1 : 0; ///< eps_v, eps_a, eps_l, eps_theta
    std::vector<bool> spring;   ///< per edge: carries a length spring
    std::vector<T> rest_length, rest_area, rest_angle, rest_volume;

    /// The paper's FLEX construction: every edge a spring except the diagonals of the faces
    /// normal to `plane`'s normal axis (3D), every hinge bending, no area or volume term; in 2D
    /// four edge springs and no bending. Rest values from m at its vertex positions.
    static wall_shape flex(const wall_mesh<D, T>& m, voxel_plane plane = voxel_plane::xy);

    /// Multiplies every rest length by f (areas f^(D-1), volumes f^D; angles unchanged).
    void dilate(T f) {
        using std::pow;
        for (T& l : rest_length)
            l *= f;
        for (T& a : rest_area)
            a *= pow(f, T(D - 1));
        for (T& v : rest_volume)
            v *= pow(f, T(D));
    }
};

/// The bending b(theta) of the shape energy in dimension D, as records name it
/// (energy/shape_term.hpp).
template <int D>
constexpr const char* bending_form() {
    return D == 3 ? "(theta - theta0)^2, theta the signed dihedral angle between a face's two "
                    "triangles (radians)"
                  : "(theta/theta0 - 1)^2, theta the angle at a vertex between its two segments";
}

template <int D, class T>
wall_shape<D, T> wall_shape<D, T>::flex(const wall_mesh<D, T>& m, voxel_plane plane) {
    wall_shape s;
    const Eigen::Map<const Eigen::Matrix<T, D, Eigen::Dynamic>> p(m.vertex[0].data(), D,
                                                                  m.vertices());
    s.spring.resize(m.edges.size());
    for (std::size_t k = 0; k < m.edges.size(); ++k) {
        const auto& e = m.edges[k];
        const bool removed = D == 3 && e.diagonal_of >= 0 &&
                             m.face_axis[std::size_t(e.diagonal_of)] == normal_axis(plane);
        s.spring[k] = !removed;
        s.rest_length.push_back((p.col(e.b) - p.col(e.a)).norm());
    }
    for (const auto& f : m.facets) {
        Eigen::Matrix<T, D, D> q;
        for (int c = 0; c < D; ++c)
            q.col(c) = p.col(f.v[std::size_t(c)]);
        s.rest_area.push_back(facet_normal<D, T>(q).norm() / (D == 3 ? T(2) : T(1)));
    }
    for (const auto& h : m.hinges) {
        Eigen::Matrix<T, D*(D + 1), 1> q, dth;
        q.template segment<D>(0) = p.col(h.a);
        q.template segment<D>(D) = p.col(h.b);
        q.template segment<D>(2 * D) = p.col(h.c);
        if constexpr (D == 3)
            q.template segment<D>(3 * D) = p.col(h.d);
        s.rest_angle.push_back(hinge_angle<D, T>(q, dth));
    }
    for (const auto& c : m.cells)
        s.rest_volume.push_back(cell_volume(m, c, p));
    return s;
}

} // namespace granvox
