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
/// points into the voxel. The same structure holds the shared mesh of a tessellation of n^D
/// voxels (tessellation_mesh), whose voxels are its cells.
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
#include "granvox/core/parameter_error.hpp"

namespace granvox {

/// How the grain-wall term weighs the facets of a face (energy/wall_term.hpp): each facet fully
/// (per_triangle, the paper's) or one plane's worth per face (per_face).
enum class wall_form { per_triangle, per_face };

inline constexpr enum_names<wall_form, 2> wall_form_names{
    "wall form", {{{wall_form::per_triangle, "per_triangle"}, {wall_form::per_face, "per_face"}}}};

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

/// The walls of one voxel or of a tessellation of voxels (tessellation_mesh).
template <int D, class T>
struct wall_mesh {
    using point = vec<D, T>;
    struct facet {
        std::array<int, D> v; ///< vertices, ordered so that facet_normal points into a cell
        int face;             ///< the flat face it belongs to
    };
    struct edge {
        int a, b;
        int diagonal_of = -1; ///< the face it splits (3D), -1 for an edge of the voxels
    };
    /// 3D: triangles (a, b, c) and (b, a, d) sharing edge (a, b). 2D: the angle at vertex b
    /// between the segments to a and to c (d unused).
    struct hinge {
        int a, b, c, d;
    };
    /// A voxel: its vertices (2^D, corner k's bit a its coordinate a), its faces and facets, each
    /// facet with whether its normal points out of this voxel (a facet shared by two voxels is
    /// oriented into one of them), and the grains it holds, [grain_begin, grain_end)
    /// (grain_end -1: every grain from grain_begin on).
    struct cell {
        std::vector<int> vertices, faces, facets;
        std::vector<bool> flipped; ///< per entry of facets
        int grain_begin = 0, grain_end = -1;
    };

    std::vector<point> vertex; ///< positions as generated
    std::vector<facet> facets;
    std::vector<edge> edges;
    std::vector<hinge> hinges;
    std::vector<int> face_axis; ///< per face: the lattice axis normal to it
    std::vector<cell> cells;
    int lattice = 1; ///< voxels per side

    int vertices() const { return int(vertex.size()); }
    int faces() const { return int(face_axis.size()); }

    /// The vertices of entry k of cell c's facets, ordered so that facet_normal points into c
    /// (a flipped facet with its last two vertices swapped: the same plane; in 3D the same first
    /// vertex, in 2D the segment reversed).
    std::array<int, D> inward(const cell& c, std::size_t k) const {
        std::array<int, D> v = facets[std::size_t(c.facets[k])].v;
        if (c.flipped[k])
            std::swap(v[D - 2], v[D - 1]);
        return v;
    }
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
        throw parameter_error("2D voxels are squares or given by {angles}; the shape '" +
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

/// The mesh of an n^D lattice of voxels with edge matrix h (a tessellation; n = 1: one voxel),
/// shared vertices, faces, facets, edges and hinges counted once.
///
/// Lattice vertex i in [0, n]^D sits at H i and has index sum_a i_a (n+1)^a; cell c in
/// [0, n)^D (index sum_a c_a n^a) holds vertices c + corner k, k's bit a its coordinate a. Faces
/// are numbered by normal axis a, then layer s in [0, n] along a, then position on the layer
/// (the lower remaining axis first); face_axis[f] = a. 3D: each face is split along the diagonal
/// from its lowest vertex into two triangles, the diagonal is an edge (diagonal_of = the face, so
/// that wall_shape::flex leaves the diagonals of one plane without a spring) and the two triangles
/// one hinge; then the lattice edges, by vertex and axis. 2D: a face is one segment and one edge;
/// the hinges are the angles at the four corners of each cell. A facet's normal points along +a
/// (into the cell above it), on the top layer s = n along -a; a cell lists the facets of its
/// faces (by axis, lower face first) with `flipped` set where the normal points out of it.
/// Counts, 3D: (n+1)^3 vertices, 3n^2(n+1) faces, 6n^2(n+1) triangles and hinges 3n^2(n+1),
/// edges 3n(n+1)^2 + 3n^2(n+1); 2D: (n+1)^2 vertices, 2n(n+1) segments = faces = edges, 4n^2
/// hinges. n = 1 is the single voxel (voxel_mesh) in the same numbering.
template <int D, class T>
wall_mesh<D, T> tessellation_mesh(const mat<D, T>& h, int n) {
    if (!(h.determinant() > T(0)))
        throw std::invalid_argument("voxel edge matrix must have a positive determinant");
    if (n < 1 || n > 256)
        throw std::invalid_argument("a tessellation has 1 to 256 voxels per side, not " +
                                    std::to_string(n));
    using index = Eigen::Matrix<int, D, 1>;
    wall_mesh<D, T> m;
    m.lattice = n;
    index stride, cstride; // vertex and cell strides
    stride[0] = cstride[0] = 1;
    for (int a = 1; a < D; ++a) {
        stride[a] = stride[a - 1] * (n + 1);
        cstride[a] = cstride[a - 1] * n;
    }
    const int nv = lattice_cells<D>(n + 1), nc = lattice_cells<D>(n);
    auto coords = [&](int k, int side) {
        index i;
        for (int a = 0; a < D; ++a, k /= side)
            i[a] = k % side;
        return i;
    };
    for (int k = 0; k < nv; ++k)
        m.vertex.push_back(h * coords(k, n + 1).template cast<T>());
    m.cells.resize(std::size_t(nc));
    for (int c = 0; c < nc; ++c) {
        auto& cell = m.cells[std::size_t(c)];
        const int origin = coords(c, n).dot(stride);
        for (int k = 0; k < (1 << D); ++k)
            cell.vertices.push_back(origin + coords(k, 2).dot(stride));
        if (nc > 1)
            cell.grain_end = 0; // no grains until they are assigned
    }
    for (int a = 0; a < D; ++a) {
        const int b = (a + 1) % D, c = (a + 2) % D; // 2D: c == a, unused
        for (int s = 0; s <= n; ++s) {
            const int positions = D == 2 ? n : n * n;
            for (int q = 0; q < positions; ++q) {
                const int f = int(m.face_axis.size());
                m.face_axis.push_back(a);
                // The face's corners in cyclic order, in lattice coordinates.
                index base = index::Zero();
                base[a] = s;
                if constexpr (D == 2) {
                    base[b] = q;
                } else {
                    base[std::min(b, c)] = q % n;
                    base[std::max(b, c)] = q / n;
                }
                constexpr std::size_t corners = 2 * (D - 1);
                std::array<index, corners> corner;
                corner[0] = base;
                corner[1] = base + index::Unit(b);
                if constexpr (D == 3) {
                    corner[2] = base + index::Unit(b) + index::Unit(c);
                    corner[3] = base + index::Unit(c);
                }
                Eigen::Matrix<T, D, D> p;
                for (int k = 0; k < D; ++k)
                    p.col(k) = corner[std::size_t(k)].template cast<T>();
                const T up = s < n ? T(1) : T(-1);           // the normal's direction along a
                if (!(facet_normal<D, T>(p)[a] * up > T(0))) // reverse, keeping the first in 3D
                    std::reverse(corner.begin() + (D == 2 ? 0 : 1), corner.end());
                std::array<int, corners> cyc;
                for (std::size_t k = 0; k < corners; ++k)
                    cyc[k] = corner[k].dot(stride);
                const int first = int(m.facets.size());
                if constexpr (D == 2) {
                    m.facets.push_back({{cyc[0], cyc[1]}, f});
                    m.edges.push_back({cyc[0], cyc[1], -1});
                } else {
                    // Split along cyc[0] - cyc[2]; both triangles keep the orientation. Hinge
                    // about (cyc[2], cyc[0]): triangle (cyc[2], cyc[0], cyc[1]) first, as
                    // wall_mesh::hinge orders them.
                    m.facets.push_back({{cyc[0], cyc[1], cyc[2]}, f});
                    m.facets.push_back({{cyc[0], cyc[2], cyc[3]}, f});
                    m.edges.push_back({cyc[0], cyc[2], f});
                    m.hinges.push_back({cyc[2], cyc[0], cyc[1], cyc[3]});
                }
                // The cells on either side: layer s (the normal points into it) and s - 1
                // (out of it), or on the top layer only s - 1, pointed into.
                for (const int layer : {s, s - 1}) {
                    if (layer < 0 || layer >= n)
                        continue;
                    index ci = base;
                    ci[a] = layer;
                    auto& cell = m.cells[std::size_t(ci.dot(cstride))];
                    const bool flipped = layer == s - 1 && s < n;
                    cell.faces.push_back(f);
                    for (int t = first; t < int(m.facets.size()); ++t) {
                        cell.facets.push_back(t);
                        cell.flipped.push_back(flipped);
                    }
                }
            }
        }
    }
    if constexpr (D == 3) {
        for (int k = 0; k < nv; ++k) {
            const index i = coords(k, n + 1);
            for (int a = 0; a < 3; ++a)
                if (i[a] < n)
                    m.edges.push_back({k, k + stride[a], -1});
        }
    } else {
        // Hinges at each cell's corners: (previous, corner, next) counterclockwise.
        const int ccw[4] = {0, 1, 3, 2};
        for (const auto& cell : m.cells)
            for (int q = 0; q < 4; ++q)
                m.hinges.push_back({cell.vertices[std::size_t(ccw[(q + 3) % 4])],
                                    cell.vertices[std::size_t(ccw[q])],
                                    cell.vertices[std::size_t(ccw[(q + 1) % 4])], -1});
    }
    return m;
}

/// The mesh of one voxel with edge matrix h: 3D, 8 vertices, 6 faces of 2 triangles, 18 edges
/// (12 of the parallelepiped, 6 face diagonals), 6 hinges; 2D, 4 vertices, segments, edges and
/// hinges.
template <int D, class T>
wall_mesh<D, T> voxel_mesh(const mat<D, T>& h) {
    return tessellation_mesh<D, T>(h, 1);
}

/// How many cells list each facet: 1 on the outside of the mesh, 2 between two voxels.
template <int D, class T>
std::vector<int> facet_uses(const wall_mesh<D, T>& m) {
    std::vector<int> uses(m.facets.size(), 0);
    for (const auto& c : m.cells)
        for (const int f : c.facets)
            ++uses[std::size_t(f)];
    return uses;
}

/// Whether each vertex lies on the outside of the mesh: on a facet that belongs to one cell only.
template <int D, class T>
std::vector<bool> exterior_vertices(const wall_mesh<D, T>& m) {
    const std::vector<int> uses = facet_uses(m);
    std::vector<bool> out(std::size_t(m.vertices()), false);
    for (std::size_t f = 0; f < m.facets.size(); ++f)
        if (uses[f] == 1)
            for (const int v : m.facets[f].v)
                out[std::size_t(v)] = true;
    return out;
}

/// What a facet with vertices p0, p1 (, p2), oriented into its cell, adds to the cell's volume
/// (2D: area): det(p_0, .., p_{D-1}) / D! with the sign of the inward orientation, +1/2 in 2D
/// and -1/6 in 3D (the cell's volume is the sum over its facets, the divergence theorem with the
/// origin as apex). With `grad`, adds the derivative by each vertex to grad[0 .. D-1]. The one
/// formula of the enclosed volume: cell_volume, walls' volume gradient and the shape energy's
/// volume term all use it. S may be an automatic-differentiation scalar.
template <int D, class S>
S facet_volume(const std::array<Eigen::Matrix<S, D, 1>, D>& p,
               std::array<Eigen::Matrix<S, D, 1>, D>* grad = nullptr) {
    using V = Eigen::Matrix<S, D, 1>;
    if constexpr (D == 2) {
        const S half = S(0.5);
        if (grad) {
            (*grad)[0] += half * V(p[1][1], -p[1][0]);
            (*grad)[1] += half * V(-p[0][1], p[0][0]);
        }
        return half * (p[0][0] * p[1][1] - p[0][1] * p[1][0]);
    } else {
        const S sixth = S(-1) / S(6);
        const V c12 = p[1].cross(p[2]);
        if (grad) {
            (*grad)[0] += sixth * c12;
            (*grad)[1] += sixth * p[2].cross(p[0]);
            (*grad)[2] += sixth * p[0].cross(p[1]);
        }
        return sixth * p[0].dot(c12);
    }
}

/// Volume (2D: area) of cell c at the vertex positions p: the sum of its facets' facet_volume.
template <int D, class T, class Points>
T cell_volume(const wall_mesh<D, T>& m, const typename wall_mesh<D, T>::cell& c, const Points& p) {
    T v = 0;
    for (std::size_t k = 0; k < c.facets.size(); ++k) {
        const auto f = m.inward(c, k);
        std::array<Eigen::Matrix<T, D, 1>, D> q;
        for (int j = 0; j < D; ++j)
            q[std::size_t(j)] = p.col(f[std::size_t(j)]);
        v += facet_volume<D, T>(q);
    }
    return v;
}

/// Volume (2D: area) enclosed by the mesh at the vertex positions p: the sum of its cells'.
template <int D, class T, class Points>
T enclosed_volume(const wall_mesh<D, T>& m, const Points& p) {
    T v = 0;
    for (const auto& c : m.cells)
        v += cell_volume(m, c, p);
    return v;
}

} // namespace granvox
