/// @file scene_record.hpp  A scene's state as a packing record (io/packing.hpp) and back: what
/// `granvox jam` stores, what `granvox moduli` and the Python module read.
///
///   io::packing_record<3> rec = io::record_of(scene, x);   // then io::write_packing(file, ...)
///   Eigen::VectorXd y = io::grain_state(rec);              // the grains' coordinates
///   auto walls = io::walls_of<fixed_walls<3>>(rec, "file.h5");
#pragma once

#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "granvox/boundary/walls.hpp"
#include "granvox/io/error.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/model/registry.hpp"
#include "granvox/scene/walled_scene.hpp"

namespace granvox::io {

/// The mesh of walls w as the record's integer tables (`springs` all 0: a flexible scene's come
/// from its rest shape, set_state_fields).
template <class Walls>
void mesh_fields(packing_record<Walls::dim, double>& rec, const Walls& w) {
    constexpr int D = Walls::dim;
    const auto& m = w.mesh();
    rec.facets.resize(Eigen::Index(m.facets.size()), D);
    rec.facet_face.resize(Eigen::Index(m.facets.size()));
    for (std::size_t k = 0; k < m.facets.size(); ++k) {
        for (int c = 0; c < D; ++c)
            rec.facets(Eigen::Index(k), c) = m.facets[k].v[std::size_t(c)];
        rec.facet_face[Eigen::Index(k)] = m.facets[k].face;
    }
    rec.edges.resize(Eigen::Index(m.edges.size()), 2);
    rec.springs.resize(Eigen::Index(m.edges.size()));
    for (std::size_t k = 0; k < m.edges.size(); ++k) {
        rec.edges(Eigen::Index(k), 0) = m.edges[k].a;
        rec.edges(Eigen::Index(k), 1) = m.edges[k].b;
        rec.springs[Eigen::Index(k)] = 0;
    }
    rec.hinges.resize(Eigen::Index(m.hinges.size()), 4);
    for (std::size_t k = 0; k < m.hinges.size(); ++k) {
        const auto& h = m.hinges[k];
        rec.hinges.row(Eigen::Index(k)) << h.a, h.b, h.c, h.d;
    }
}

/// The fields of a packing record that scene s in state x gives: grain positions and radii, the
/// potential's name, the boundary name, the cell, and for walls the lattice, voxel grains,
/// vertices, free vertices, wall form and mesh. How it was made (protocol, seed) and what was
/// measured (results) are the caller's; the shape name and FLEX plane of a voxel too. Throws
/// std::invalid_argument on a state with a non-finite coordinate (the reader refuses one too).
template <class Scene>
void set_state_fields(packing_record<Scene::dim, double>& rec, const Scene& s,
                      const Eigen::VectorXd& x) {
    constexpr int D = Scene::dim;
    s.check_size(x);
    if (!x.allFinite())
        throw std::invalid_argument("the state has a non-finite coordinate: a packing with NaN "
                                    "or infinite positions is not recorded");
    rec.positions =
        Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>>(x.data(), D, s.size());
    rec.radius = s.radius();
    rec.potential = std::string(Scene::potential_type::name());
    static_assert(!model::boundary_name_of<Scene>().empty(), "a scene of no packing boundary");
    rec.boundary = std::string(model::boundary_name_of<Scene>());
    if constexpr (Scene::has_vertices) {
        // A tessellation's frame is n times its voxels' edge matrix (walls::tessellation).
        const auto& mesh = s.boundary().mesh();
        rec.lattice = mesh.lattice;
        rec.cell = s.boundary().geometry().cell() / double(mesh.lattice);
        rec.voxel_grains.clear();
        if (mesh.lattice > 1)
            for (const auto& c : mesh.cells)
                rec.voxel_grains.push_back(c.grain_end - c.grain_begin);
        rec.vertices = s.vertex_positions(x);
        rec.free_vertices.clear();
        for (const bool f : s.boundary().free())
            rec.free_vertices.push_back(f ? 1 : 0);
        rec.wall_form = std::string(wall_form_names.name(s.boundary().form()));
        mesh_fields(rec, s.boundary());
        if constexpr (Scene::boundary_type::flexible) {
            const auto& shape = rest_shape(s);
            for (std::size_t k = 0; k < shape.spring.size(); ++k)
                rec.springs[Eigen::Index(k)] = shape.spring[k] ? 1 : 0;
            rec.shape_strengths = {{"eps_v", double(shape.volume)},
                                   {"eps_a", double(shape.area)},
                                   {"eps_l", double(shape.length)},
                                   {"eps_theta", double(shape.bending)}};
            rec.bending_form = bending_form<D>();
        }
    } else {
        rec.cell = s.boundary().cell();
    }
}

/// The record of scene s in state x (set_state_fields); protocol and results empty.
template <class Scene>
packing_record<Scene::dim, double> record_of(const Scene& s, const Eigen::VectorXd& x) {
    packing_record<Scene::dim, double> rec;
    set_state_fields(rec, s, x);
    return rec;
}

/// The grains' coordinates of a record as a state vector (D per grain, grain order): the whole
/// state of a periodic or fixed scene; a flexible scene's free vertices follow (scene::set_free).
template <int D>
Eigen::VectorXd grain_state(const packing_record<D, double>& rec) {
    return Eigen::Map<const Eigen::VectorXd>(rec.positions.data(), D * rec.positions.cols());
}

/// Walls of the kind of Scene rebuilt from a record: the mesh of its voxel or tessellation
/// (`cell`, a voxel's edge matrix at rest, and `lattice`), the stored vertex positions, every
/// vertex held. Throws input_error on a record that does not fit (another mesh or vertex count,
/// unknown form).
template <class Walls>
Walls walls_of(const packing_record<Walls::dim, double>& rec, const std::string& file) {
    constexpr int D = Walls::dim;
    const auto form = [&] {
        try {
            return wall_form_names.parse(rec.wall_form);
        } catch (const std::invalid_argument&) {
            throw input_error(file, "unknown wall_form '" + rec.wall_form + "'");
        }
    }();
    if (!(rec.cell.determinant() > 0))
        throw input_error(file, "the voxel cell has a non-positive determinant");
    Walls w = [&] {
        if (rec.lattice == 1)
            return Walls::voxel(rec.cell, form);
        const std::vector<int> grains(rec.voxel_grains.begin(), rec.voxel_grains.end());
        return Walls::tessellation(rec.cell, int(rec.lattice), grains, form);
    }();
    if (rec.vertices.cols() != w.mesh().vertices())
        throw input_error(file, "the mesh has " + std::to_string(w.mesh().vertices()) +
                                    " vertices; the packing stores " +
                                    std::to_string(rec.vertices.cols()));
    w.vertices() = rec.vertices;
    packing_record<D, double> mesh;
    mesh_fields(mesh, w);
    const auto same = [](const auto& a, const auto& b) {
        return a.rows() == b.rows() && a.cols() == b.cols() && a == b;
    };
    if (!same(mesh.facets, rec.facets) || !same(mesh.facet_face, rec.facet_face) ||
        !same(mesh.edges, rec.edges) || !same(mesh.hinges, rec.hinges))
        throw input_error(file, "the stored mesh is not the one of its cell and lattice ("
                                "another topology)");
    return w;
}

/// The rest shape of flexible walls w that a record describes: the FLEX construction of w's mesh
/// with the record's `flex_plane`. Throws input_error on an unknown plane.
template <class Walls>
wall_shape<Walls::dim, double> rest_shape_of(const packing_record<Walls::dim, double>& rec,
                                             const Walls& w, const std::string& file) {
    constexpr int D = Walls::dim;
    wall_shape<D, double> shape;
    try {
        shape = wall_shape<D, double>::flex(w.mesh(), voxel_plane_names.parse(rec.flex_plane));
    } catch (const std::invalid_argument&) {
        throw input_error(file, "unknown flex_plane '" + rec.flex_plane + "'");
    }
    if (!rec.bending_form.empty() && rec.bending_form != bending_form<D>())
        throw input_error(file, "mesh/bending_form '" + rec.bending_form + "' is not granvox's (" +
                                    bending_form<D>() + ")");
    // The strengths the record's energy had (absent in older files: the defaults).
    for (const auto& [k, v] : rec.shape_strengths) {
        double& target = k == "eps_v"   ? shape.volume
                         : k == "eps_a" ? shape.area
                         : k == "eps_l" ? shape.length
                                        : shape.bending;
        target = v;
    }
    return shape;
}

} // namespace granvox::io
