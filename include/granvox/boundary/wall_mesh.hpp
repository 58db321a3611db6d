/// @file wall_mesh.hpp  The wall mesh of a voxel, generated from D: vertices, facets (the
/// triangles of 3D walls, the segments of 2D walls) grouped into faces, edges and hinges, and the
/// voxel shapes of the paper (Sec. II A) by their angles.
///
/// 3D: a parallelepiped with 8 vertices, 6 faces of 2 triangles each (12 facets), 18 edges (the 12
/// edges of the parallelepiped and the diagonal of each face along which it is split) and 6 hinges
/// (the two triangles of each face, bending about its diagonal). 2D: a parallelogram with 4
/// vertices, 4 faces of one segment each, 4 edges and 4 hinges (the angle at each vertex).
/// Vertex k sits at H c_k with c_k the unit-cube corner whose coordinate a is bit a of k; H is the
/// matrix of the voxel's edge vectors. Facets are ordered so that their normal (facet_normal)
/// points into the voxel. The same structure will hold the shared mesh of a tessellation.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/dimension.hpp"
#include "granvox/core/enum_names.hpp"

namespace granvox {

/// The (unnormalised) normal of a facet with vertices p_0 .. p_{D-1}: in 2D the segment direction
/// turned by +90 degrees, in 3D (p_1 - p_0) x (p_2 - p_0). Its length is the facet's area (2D:
/// length; 3D: twice the area).
template <int D, class S>
Eigen::Matrix<S, D, 1> facet_normal(const Eigen::Matrix<S, D, D>& p) {
    if constexpr (D == 2) {
        const Eigen::Matrix<S, 2, 1> e = p.col(1) - p.col(0);
        return Eigen::Matrix<S, 2, 1>(-e[1], e[0]);
    } else {
        return (p.col(1) - p.col(0)).cross(p.col(2) - p.col(0));
    }
}

/// The walls of one voxel (and, later, of a tessellation).
template <int D, class T>
struct wall_mesh {
    using point = vec<D, T>;
    struct facet {
        std::array<int, D> v; ///< vertices, ordered so that facet_normal points inwards
        int face;             ///< the flat face it belongs to
    };
    struct edge {
        int a, b;
        int diagonal_of = -1; ///< the face it splits (3D), -1 for an edge of the voxel
    };
    /// 3D: triangles (a, b, c) and (b, a, d) sharing edge (a, b). 2D: the angle at vertex b
    /// between the segments to a and to c (d unused).
    struct hinge {
        int a, b, c, d;
    };

    std::vector<point> vertex; ///< positions of the voxel as generated
    std::vector<facet> facets;
    std::vector<edge> edges;
    std::vector<hinge> hinges;
    int faces = 0;
    /// Voxels: each with its vertices, faces and facets, and the grains it holds,
    /// [grain_begin, grain_end) (grain_end -1: every grain from grain_begin on). One voxel here,
    /// many in a tessellation.
    struct cell {
        std::vector<int> vertices, faces, facets;
        int grain_begin = 0, grain_end = -1;
    };
    std::vector<cell> cells;

    int vertices() const { return int(vertex.size()); }
};

/// The planes of a voxel whose faces are split without a spring on the diagonal (FLEX).
enum class voxel_plane { xy, xz, yz };

inline constexpr enum_names<voxel_plane, 3> voxel_plane_names{
    "plane", {{{voxel_plane::xy, "xy"}, {voxel_plane::xz, "xz"}, {voxel_plane::yz, "yz"}}}};

/// The axis normal to plane p: z for xy, y for xz, x for yz.
constexpr int normal_axis(voxel_plane p) {
    return p == voxel_plane::xy ? 2 : p == voxel_plane::xz ? 1 : 0;
}

/// The voxel shapes of the paper (Sec. II A; Fig. 1a).
enum class voxel_shape { cubic, rhombohedral, triclinic };

inline constexpr enum_names<voxel_shape, 3> voxel_shape_names{
    "shape",
    {{{voxel_shape::cubic, "cubic"},
      {voxel_shape::rhombohedral, "rhombohedral"},
      {voxel_shape::triclinic, "triclinic"}}}};

/// Angles between the edge vectors of a voxel, in degrees: 3D (theta_xy, theta_xz, theta_yz)
/// between (a, b), (a, c), (b, c); 2D theta_xy only.
template <int D>
std::array<double, D == 2 ? 1 : 3> voxel_angles(voxel_shape s) {
    if constexpr (D == 2) {
        if (s == voxel_shape::cubic)
            return {90.0};
        throw std::invalid_argument("2D voxels are squares or given by --angles; the shape '" +
                                    std::string(voxel_shape_names.name(s)) + "' is 3D only");
    } else {
        switch (s) {
        case voxel_shape::cubic:
            return {90.0, 90.0, 90.0};
        case voxel_shape::rhombohedral:
            return {75.0, 75.0, 75.0};
        case voxel_shape::triclinic:
            return {75.0, 60.0, 45.0};
        }
        return {90.0, 90.0, 90.0};
    }
}

/// The edge matrix H (columns: unit edge vectors a, b, c) with the given angles, det H > 0:
/// a along x, b in the xy plane, c completing. Throws std::invalid_argument for angles that give
/// no cell (or a cell of volume below 1e-3, nearly flat).
template <int D, class T>
mat<D, T> voxel_cell(const std::array<double, D == 2 ? 1 : 3>& angles_deg) {
    using std::cos, std::sin, std::sqrt;
    const T deg = std::numbers::pi_v<T> / T(180);
    for (double a : angles_deg)
        if (!(a > 0.0 && a < 180.0))
            throw std::invalid_argument("voxel angles must lie strictly between 0 and 180 degrees");
    mat<D, T> h = mat<D, T>::Zero();
    const T gxy = T(angles_deg[0]) * deg;
    h(0, 0) = 1;
    h(0, 1) = cos(gxy);
    h(1, 1) = sin(gxy);
    if constexpr (D == 3) {
        const T gxz = T(angles_deg[1]) * deg, gyz = T(angles_deg[2]) * deg;
        const T cx = cos(gxz);
        const T cy = (cos(gyz) - cos(gxz) * cos(gxy)) / sin(gxy);
        const T cz2 = T(1) - cx * cx - cy * cy;
        if (!(cz2 > T(1e-6)))
            throw std::invalid_argument("voxel angles (" + std::to_string(angles_deg[0]) + ", " +
                                        std::to_string(angles_deg[1]) + ", " +
                                        std::to_string(angles_deg[2]) + ") give no parallelepiped");
        h(0, 2) = cx;
        h(1, 2) = cy;
        h(2, 2) = sqrt(cz2);
    }
    if (!(h.determinant() > T(1e-3)))
        throw std::invalid_argument("voxel angles give a nearly flat cell (volume " +
                                    std::to_string(double(h.determinant())) + " of a unit cube)");
    return h;
}

/// The mesh of one voxel with edge matrix h. In 3D each face is split along the diagonal from
/// its lowest-numbered vertex; `plane` names the faces whose diagonals the FLEX construction
/// leaves without a spring (edge::diagonal_of tells which face a diagonal splits).
template <int D, class T>
wall_mesh<D, T> voxel_mesh(const mat<D, T>& h) {
    if (!(h.determinant() > T(0)))
        throw std::invalid_argument("voxel edge matrix must have a positive determinant");
    wall_mesh<D, T> m;
    constexpr int nv = 1 << D;
    auto corner = [](int k) {
        Eigen::Matrix<T, D, 1> c;
        for (int a = 0; a < D; ++a)
            c[a] = T((k >> a) & 1);
        return c;
    };
    for (int k = 0; k < nv; ++k)
        m.vertex.push_back(h * corner(k));
    const vec<D, T> centre = vec<D, T>::Constant(T(0.5));
    typename wall_mesh<D, T>::cell cell;
    for (int k = 0; k < nv; ++k)
        cell.vertices.push_back(k);
    // Faces: axis a, side s (coordinate a of every vertex equal to s), face id 2 a + s. Their
    // vertices in cyclic order around the face, orientation fixed on the unit cube.
    for (int a = 0; a < D; ++a)
        for (int s = 0; s < 2; ++s) {
            const int f = 2 * a + s;
            cell.faces.push_back(f);
            std::vector<int> cyc;
            if constexpr (D == 2) {
                const int b = 1 - a;
                cyc = {s << a, (s << a) | (1 << b)};
            } else {
                const int b = (a + 1) % 3, c = (a + 2) % 3;
                const int base = s << a;
                cyc = {base, base | (1 << b), base | (1 << b) | (1 << c), base | (1 << c)};
            }
            auto inward = [&](const std::vector<int>& v) {
                Eigen::Matrix<T, D, D> p;
                for (int q = 0; q < D; ++q)
                    p.col(q) = corner(v[std::size_t(q)]);
                return facet_normal<D, T>(p).dot(centre - p.col(0)) > T(0);
            };
            if (!inward(cyc)) // reverse the orientation, keeping the first vertex in 3D
                std::reverse(cyc.begin() + (D == 2 ? 0 : 1), cyc.end());
            cell.facets.push_back(int(m.facets.size()));
            if constexpr (D == 2) {
                m.facets.push_back({{cyc[0], cyc[1]}, f});
                m.edges.push_back({cyc[0], cyc[1], -1});
            } else {
                // Split along the diagonal cyc[0] - cyc[2]; both triangles keep the orientation.
                m.facets.push_back({{cyc[0], cyc[1], cyc[2]}, f});
                cell.facets.push_back(int(m.facets.size()));
                m.facets.push_back({{cyc[0], cyc[2], cyc[3]}, f});
                m.edges.push_back({cyc[0], cyc[2], f});
                // Hinge about (cyc[2], cyc[0]): triangle (cyc[2], cyc[0], cyc[1]) is the first
                // facet, (cyc[0], cyc[2], cyc[3]) the second, as wall_mesh::hinge orders them.
                m.hinges.push_back({cyc[2], cyc[0], cyc[1], cyc[3]});
            }
        }
    m.faces = 2 * D;
    if constexpr (D == 3) {
        for (int k = 0; k < nv; ++k)
            for (int a = 0; a < 3; ++a)
                if (!((k >> a) & 1))
                    m.edges.push_back({k, k | (1 << a), -1});
    } else {
        // Hinges at the vertices: (previous, vertex, next) counterclockwise.
        const int ccw[4] = {0, 1, 3, 2};
        for (int q = 0; q < 4; ++q)
            m.hinges.push_back({ccw[(q + 3) % 4], ccw[q], ccw[(q + 1) % 4], -1});
    }
    m.cells.push_back(std::move(cell));
    return m;
}

/// Volume (2D: area) enclosed by the facets at the vertex positions p:
/// V = sum_facets det(p_0, .., p_{D-1}) / D!, with the sign of the inward orientation.
template <int D, class T, class Points>
T enclosed_volume(const wall_mesh<D, T>& m, const Points& p) {
    T v = 0;
    for (const auto& f : m.facets) {
        Eigen::Matrix<T, D, D> q;
        for (int k = 0; k < D; ++k)
            q.col(k) = p.col(f.v[std::size_t(k)]);
        v += q.determinant();
    }
    return D == 2 ? v / T(2) : -v / T(6);
}

} // namespace granvox
