/// @file walls.hpp  Walled boundaries: grains in open space, held in by the facets of a wall mesh
/// whose vertices are held (FIX) or may be freed (FLEX, with the shape energy of the walls).
///
/// The mesh is one voxel's or a tessellation's (many voxels, shared vertices and facets, each
/// voxel's grains apart from the others'). The boundary owns the mesh, the position of every
/// vertex and which vertices are free. The
/// positions of free vertices live in the scene's state vector (scene/basic_scene.hpp): the copy
/// here is then the one of the last set_free or hold_vertices of the scene. The energy terms (the
/// grain-wall term, and for FLEX the shape term) are the scene's: boundary_terms in
/// scene/walled_scene.hpp.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

#include "granvox/boundary/open_space.hpp"
#include "granvox/boundary/wall_mesh.hpp"
#include "granvox/core/sample.hpp"

namespace granvox {

/// A walled boundary. Flexible = false (FIX): every vertex held, no shape energy, no vertex in
/// the state. Flexible = true (FLEX): vertices free or held at run time, shape energy U_w (the
/// scene's shape term, which carries the rest shape).
template <int D, real_scalar T, bool Flexible>
requires spatial_dimension<D>
class walls {
  public:
    static constexpr int dim = D;
    using scalar = T;
    static constexpr bool has_images = false;
    /// Moving the grains alone changes U_gw: no global zero mode of the grains.
    static constexpr bool translation_invariant = false;
    static constexpr bool rotation_invariant = false;
    static constexpr bool has_vertices = true;
    static constexpr bool flexible = Flexible;
    using geometry_type = open_space<D, T>;
    using vertex_matrix = Eigen::Matrix<T, D, Eigen::Dynamic>;

    /// Walls of mesh m (vertex positions as in m), every vertex held. `frame`: a matrix that
    /// follows the deformations (open_space), the edge matrix of the voxel or tessellation.
    /// Cells with several voxels must give each its grains, in order from grain 0 without gaps
    /// (wall_mesh::cell): grains of different cells do not interact. Throws
    /// std::invalid_argument otherwise.
    walls(wall_mesh<D, T> m, const mat<D, T>& frame, wall_form form = wall_form::per_triangle)
        : mesh_(std::move(m)), geometry_(frame), form_(form) {
        vertices_.resize(D, mesh_.vertices());
        for (int k = 0; k < mesh_.vertices(); ++k)
            vertices_.col(k) = mesh_.vertex[std::size_t(k)];
        free_.assign(std::size_t(mesh_.vertices()), false);
        if (mesh_.cells.size() > 1) {
            std::vector<int> group;
            for (std::size_t c = 0; c < mesh_.cells.size(); ++c) {
                const auto& cell = mesh_.cells[c];
                if (cell.grain_begin != int(group.size()) || cell.grain_end < cell.grain_begin)
                    throw std::invalid_argument(
                        "the voxels of a tessellation hold consecutive ranges of grains from "
                        "grain 0; voxel " +
                        std::to_string(c) + " holds [" + std::to_string(cell.grain_begin) + ", " +
                        std::to_string(cell.grain_end) + ")");
                group.resize(std::size_t(cell.grain_end), int(c));
            }
            geometry_.set_groups(std::move(group));
        }
    }

    /// One voxel with edge matrix h (boundary/wall_mesh.hpp).
    static walls voxel(const mat<D, T>& h, wall_form form = wall_form::per_triangle) {
        return walls(voxel_mesh<D, T>(h), h, form);
    }

    /// A tessellation of n^D voxels of edge matrix h (tessellation_mesh), voxel c holding the
    /// next grains[c] grains; every vertex held (set_free_mask frees some). Frame: n h.
    static walls tessellation(const mat<D, T>& h, int n, const std::vector<int>& grains,
                              wall_form form = wall_form::per_triangle) {
        wall_mesh<D, T> m = tessellation_mesh<D, T>(h, n);
        if (grains.size() != m.cells.size())
            throw std::invalid_argument("a tessellation of " + std::to_string(m.cells.size()) +
                                        " voxels needs as many grain counts, not " +
                                        std::to_string(grains.size()));
        int next = 0;
        for (std::size_t c = 0; c < m.cells.size(); ++c) {
            if (grains[c] < 0)
                throw std::invalid_argument("a voxel cannot hold a negative number of grains");
            m.cells[c].grain_begin = next;
            m.cells[c].grain_end = next += grains[c];
        }
        return walls(std::move(m), mat<D, T>(T(n) * h), form);
    }

    /// Grains the cells hold in all (-1: the last cell takes every grain from its first on).
    Eigen::Index grains() const { return mesh_.cells.back().grain_end; }

    const wall_mesh<D, T>& mesh() const { return mesh_; }
    const geometry_type& geometry() const { return geometry_; }
    wall_form form() const { return form_; }
    /// Vertex positions (held ones authoritative; free ones as last synchronised by the scene).
    const vertex_matrix& vertices() const { return vertices_; }
    vertex_matrix& vertices() { return vertices_; }
    const std::vector<bool>& free() const { return free_; }

    /// Marks which vertices are free; the scene keeps the state in step (scene::set_free).
    void set_free_mask(std::vector<bool> mask) {
        if (mask.size() != free_.size())
            throw std::invalid_argument("free mask has " + std::to_string(mask.size()) +
                                        " entries for " + std::to_string(free_.size()) +
                                        " vertices");
        if constexpr (!Flexible)
            for (const bool f : mask)
                if (f)
                    throw std::invalid_argument("fixed walls (FIX) hold every vertex; free "
                                                "vertices need flexible walls (FLEX)");
        free_ = std::move(mask);
    }

    /// Volume (2D: area) inside the walls at vertex positions p (D x vertices).
    template <class Points>
    T volume(const Points& p) const {
        return enclosed_volume(mesh_, p);
    }
    T volume() const { return volume(vertices_); }

    /// dV/dp of every vertex (D x vertices) at positions p.
    template <class Points>
    vertex_matrix volume_gradient(const Points& p) const {
        vertex_matrix g = vertex_matrix::Zero(D, p.cols());
        for (const auto& c : mesh_.cells)
            for (std::size_t k = 0; k < c.facets.size(); ++k) {
                const std::array<int, D> v = mesh_.inward(c, k);
                std::array<vec<D, T>, D> q, dq;
                for (std::size_t j = 0; j < std::size_t(D); ++j) {
                    q[j] = p.col(v[j]);
                    dq[j].setZero();
                }
                facet_volume<D, T>(q, &dq);
                for (std::size_t j = 0; j < std::size_t(D); ++j)
                    g.col(v[j]) += dq[j];
            }
        return g;
    }

    /// Affine deformation of the stored vertices and of the frame (x -> F x).
    void deform(const mat<D, T>& F) {
        vertices_ = F * vertices_;
        geometry_.deform(F);
    }

    /// A change of the unit of length by f: positions (the shape term scales its rest shape).
    void dilate(T f) { deform(mat<D, T>(f * mat<D, T>::Identity())); }

  private:
    wall_mesh<D, T> mesh_;
    geometry_type geometry_;
    wall_form form_;
    vertex_matrix vertices_;
    std::vector<bool> free_;
};

/// The free vertices of a tessellation: every interior vertex (on no facet of a single voxel),
/// and `free_exterior` exterior vertices drawn at random with `seed` (core/sample.hpp: the same
/// vertices on every platform). Throws std::invalid_argument if there are fewer exterior
/// vertices.
template <int D, class T>
std::vector<bool> tessellation_free_mask(const wall_mesh<D, T>& m, int free_exterior = 0,
                                         std::uint64_t seed = 0) {
    const std::vector<bool> exterior = exterior_vertices(m);
    std::vector<bool> mask(exterior.size());
    std::vector<int> outside;
    for (std::size_t v = 0; v < exterior.size(); ++v) {
        mask[v] = !exterior[v];
        if (exterior[v])
            outside.push_back(int(v));
    }
    if (free_exterior < 0 || std::size_t(free_exterior) > outside.size())
        throw std::invalid_argument("cannot free " + std::to_string(free_exterior) + " of " +
                                    std::to_string(outside.size()) + " exterior vertices");
    for (const std::size_t k :
         sample_without_replacement(outside.size(), std::size_t(free_exterior), seed))
        mask[std::size_t(outside[k])] = true;
    return mask;
}

/// Fixed walls (the paper's FIX).
template <int D, real_scalar T = double>
using fixed_walls = walls<D, T, false>;
/// Flexible walls (the paper's FLEX).
template <int D, real_scalar T = double>
using flexible_walls = walls<D, T, true>;

} // namespace granvox
