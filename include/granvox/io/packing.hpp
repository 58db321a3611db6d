/// @file packing.hpp  Storage of a packing in HDF5 (schema in docs/FORMAT.md, read back bit for
/// bit); other codes' formats: io/extxyz.hpp, io/lammps.hpp, io/gsd.hpp.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/dimension.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/version.hpp"

namespace granvox::io {

/// A measured scalar of a record: a number, or a count (stored as int64: integers stay integers).
using record_scalar = std::variant<double, std::int64_t>;

/// One packing: its state, how it was made, and what was measured on it.
template <int D, class T = double>
struct packing_record {
    Eigen::Matrix<T, D, Eigen::Dynamic> positions; ///< unwrapped grain centres, one per column
    Eigen::Matrix<T, Eigen::Dynamic, 1> radius;
    /// PBC: lattice vectors as columns. Walls: the voxel's edge matrix at rest (the mesh and,
    /// for FLEX, the rest shape of the walls are generated from it: boundary/wall_mesh.hpp).
    mat<D, T> cell = mat<D, T>::Identity();
    std::string boundary = "pbc"; ///< "pbc", "fix" or "flex"
    /// Walls only: every vertex position (one per column, mesh order), whether it is free (1)
    /// or held (0), the grain-wall form, the FLEX plane without diagonal springs, and the shape
    /// name ("cubic", ..., or "angles").
    Eigen::Matrix<T, D, Eigen::Dynamic> vertices;
    std::vector<std::int64_t> free_vertices;
    std::string wall_form, flex_plane, shape;
    /// Walls only: the mesh, rows of vertex indices: facets [F, D] (inward orientation) with the
    /// face of each, edges [E, 2] with whether each carries a spring (FLEX), hinges [H, 4].
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, D> facets;
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> facet_face;
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, 2> edges;
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> springs;
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, 4> hinges;
    /// FLEX only: the strengths of the shape energy, eps_v, eps_a, eps_l and eps_theta (paper
    /// Eq. (3); 2D: eps_theta = 0, its hinges carry no energy), and the bending form b(theta),
    /// stored as attributes of 'mesh'. Empty: the defaults (a file of granvox 0.x before them).
    std::map<std::string, double> shape_strengths;
    std::string bending_form;
    /// Walls only: voxels per side (1: one voxel; above 1 a tessellation, whose `cell` is the
    /// edge matrix of one of its voxels, not of the whole) and, for a tessellation, the grains of
    /// each voxel in voxel order (boundary/wall_mesh.hpp), grain order following.
    std::int64_t lattice = 1;
    std::vector<std::int64_t> voxel_grains;
    std::string potential = "harmonic";
    std::uint64_t seed = 0;
    std::map<std::string, double> protocol;       ///< protocol parameters by name
    std::map<std::string, record_scalar> results; ///< measured scalars by name
    std::string protocol_name;
    std::string library_version = version_string;
};

/// Writes `p` into group `path` of `file` (created; must not exist yet).
template <int D, class T>
void write_packing(h5_file& file, const std::string& path, const packing_record<D, T>& p) {
    h5_group g = file.require_group(path);
    const Eigen::Matrix<T, Eigen::Dynamic, D> pos = p.positions.transpose();
    g.write_dataset("positions", pos);
    g.write_dataset("radius", p.radius);
    g.write_dataset("cell", p.cell);
    g.set_attribute("dimension", std::int64_t(D));
    g.set_attribute("n_grains", std::int64_t(p.radius.size()));
    g.set_attribute("boundary", p.boundary);
    g.set_attribute("potential", p.potential);
    g.set_attribute("seed", std::int64_t(p.seed));
    g.set_attribute("protocol", p.protocol_name);
    g.set_attribute("granvox_version", p.library_version);
    g.set_attribute("scalar", sizeof(T) == sizeof(double) ? "float64" : "long double");
    if (p.boundary != "pbc") {
        const Eigen::Matrix<T, Eigen::Dynamic, D> v = p.vertices.transpose();
        g.write_dataset("vertices", v);
        g.write_dataset("free_vertices", p.free_vertices);
        g.set_attribute("wall_form", p.wall_form);
        g.set_attribute("flex_plane", p.flex_plane);
        g.set_attribute("shape", p.shape);
        h5_group m = g.require_group("mesh");
        m.write_dataset("facets", p.facets);
        m.write_dataset("facet_face", p.facet_face);
        m.write_dataset("edges", p.edges);
        m.write_dataset("springs", p.springs);
        m.write_dataset("hinges", p.hinges);
        for (const auto& [name, strength] : p.shape_strengths)
            m.set_attribute(name, strength);
        if (!p.bending_form.empty())
            m.set_attribute("bending_form", p.bending_form);
        if (p.lattice != 1) {
            g.set_attribute("lattice", p.lattice);
            g.write_dataset("voxel_grains", p.voxel_grains);
        }
    }
    h5_group prm = g.require_group("protocol_parameters");
    for (const auto& [k, v] : p.protocol)
        prm.set_attribute(k, v);
    h5_group res = g.require_group("results");
    for (const auto& [k, v] : p.results) {
        const std::string& name = k; // (a structured binding is not captured before C++20's fix)
        std::visit([&](auto value) { res.set_attribute(name, value); }, v);
    }
}

namespace detail {

/// Throws input_error unless every entry of dataset `name`, read as `m` in the file's [row,
/// column] layout, is finite and, when `positive`, above zero; the message names the dataset and
/// the first bad entry.
template <class Matrix>
void require_finite(const h5_file& file, const std::string& path, const std::string& name,
                    const Matrix& m, bool positive = false) {
    using std::isfinite;
    for (Eigen::Index r = 0; r < m.rows(); ++r) // the file's order: row-major
        for (Eigen::Index c = 0; c < m.cols(); ++c) {
            const auto v = m(r, c);
            if (isfinite(v) && (!positive || v > 0))
                continue;
            std::ostringstream what;
            what << "packing '" << path << "': dataset '" << name << "' has "
                 << (isfinite(v) ? "a non-positive" : "a non-finite") << " value (" << double(v)
                 << ") at [" << r;
            if constexpr (Matrix::ColsAtCompileTime != 1) // a 2D dataset, even of one row
                what << ", " << c;
            what << "]";
            throw input_error(file.file_name(), what.str());
        }
}

} // namespace detail

/// Reads the packing stored in group `path`; throws input_error naming what is missing or wrong
/// (a non-finite coordinate, radius, cell or vertex entry, or a radius <= 0, named by dataset and
/// index).
template <int D, class T>
packing_record<D, T> read_packing(const h5_file& file, const std::string& path) {
    const h5_group g = file.open_group(path);
    if (g.attribute_int64("dimension") != D)
        throw input_error(file.file_name(), "packing '" + path + "' has dimension " +
                                                std::to_string(g.attribute_int64("dimension")) +
                                                ", expected " + std::to_string(D));
    packing_record<D, T> p;
    const auto pos = g.read_matrix<T, Eigen::Dynamic, D>("positions");
    detail::require_finite(file, path, "positions", pos);
    p.positions = pos.transpose();
    p.radius = g.read_matrix<T, Eigen::Dynamic, 1>("radius");
    if (p.radius.size() != p.positions.cols())
        throw input_error(file.file_name(),
                          "packing '" + path + "': " + std::to_string(p.radius.size()) +
                              " radii for " + std::to_string(p.positions.cols()) + " grains");
    p.cell = g.read_matrix<T, D, D>("cell");
    detail::require_finite(file, path, "radius", p.radius, true);
    detail::require_finite(file, path, "cell", p.cell);
    p.boundary = g.attribute_string("boundary");
    if (p.boundary != "pbc") {
        if (!g.is_dataset("vertices"))
            throw input_error(file.file_name(), "packing '" + path + "' has boundary '" +
                                                    p.boundary + "' but no dataset 'vertices'");
        const auto vertices = g.read_matrix<T, Eigen::Dynamic, D>("vertices");
        detail::require_finite(file, path, "vertices", vertices);
        p.vertices = vertices.transpose();
        p.free_vertices = g.read_vector<std::int64_t>("free_vertices");
        if (p.free_vertices.size() != std::size_t(p.vertices.cols()))
            throw input_error(file.file_name(),
                              "packing '" + path + "': " + std::to_string(p.free_vertices.size()) +
                                  " free flags for " + std::to_string(p.vertices.cols()) +
                                  " vertices");
        p.wall_form = g.attribute_string("wall_form");
        p.flex_plane = g.attribute_string("flex_plane");
        p.shape = g.attribute_string("shape");
        if (!g.is_group("mesh"))
            throw input_error(file.file_name(), "packing '" + path + "' has boundary '" +
                                                    p.boundary + "' but no group 'mesh'");
        const h5_group m = g.open_group("mesh");
        p.facets = m.read_matrix<std::int64_t, Eigen::Dynamic, D>("facets");
        p.facet_face = m.read_matrix<std::int64_t, Eigen::Dynamic, 1>("facet_face");
        p.edges = m.read_matrix<std::int64_t, Eigen::Dynamic, 2>("edges");
        p.springs = m.read_matrix<std::int64_t, Eigen::Dynamic, 1>("springs");
        p.hinges = m.read_matrix<std::int64_t, Eigen::Dynamic, 4>("hinges");
        for (const char* k : {"eps_v", "eps_a", "eps_l", "eps_theta"})
            if (m.has_attribute(k)) {
                const double v = m.attribute_double(k);
                if (!(v >= 0 && std::isfinite(v)))
                    throw input_error(file.file_name(), "packing '" + path + "': mesh/" + k +
                                                            " must be finite and >= 0");
                p.shape_strengths[k] = v;
            }
        if (m.has_attribute("bending_form"))
            p.bending_form = m.attribute_string("bending_form");
        if (g.has_attribute("lattice")) {
            p.lattice = g.attribute_int64("lattice");
            if (p.lattice < 1 || p.lattice > 256)
                throw input_error(file.file_name(), "packing '" + path + "': lattice " +
                                                        std::to_string(p.lattice) +
                                                        " voxels per side (expected 1 to 256)");
            p.voxel_grains = g.read_vector<std::int64_t>("voxel_grains");
            std::int64_t cells = 1, total = 0;
            bool negative = false;
            for (int a = 0; a < D; ++a)
                cells *= p.lattice;
            for (const std::int64_t k : p.voxel_grains) {
                negative = negative || k < 0;
                total += k;
            }
            if (negative || std::int64_t(p.voxel_grains.size()) != cells ||
                total != p.positions.cols())
                throw input_error(file.file_name(), "packing '" + path +
                                                        "': 'voxel_grains' must give the grains "
                                                        "of each of the " +
                                                        std::to_string(cells) + " voxels (>= 0, " +
                                                        std::to_string(p.positions.cols()) +
                                                        " in all)");
        }
    }
    p.potential = g.attribute_string("potential");
    p.seed = std::uint64_t(g.attribute_int64("seed"));
    p.protocol_name = g.attribute_string("protocol");
    p.library_version = g.attribute_string("granvox_version");
    const h5_group prm = g.open_group("protocol_parameters");
    for (const auto& k : prm.attribute_names())
        p.protocol[k] = prm.attribute_double(k);
    const h5_group res = g.open_group("results");
    for (const auto& k : res.attribute_names())
        p.results[k] = res.integer_attribute(k) ? record_scalar(res.attribute_int64(k))
                                                : record_scalar(res.attribute_double(k));
    return p;
}

} // namespace granvox::io
