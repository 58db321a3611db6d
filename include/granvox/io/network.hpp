/// @file network.hpp  A spring network (model/spring_network.hpp) in HDF5: written by granvox or
/// by any HDF5 writer to the schema of docs/FORMAT.md ("Spring networks"), read back bit for bit
/// with every entry checked.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "granvox/io/hdf5.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/model/spring_network.hpp"
#include "granvox/version.hpp"

namespace granvox::io {

/// A stored spring network: the network, and what readers print of it.
template <int D>
struct network_record {
    spring_network<D, double> network;
    std::string potential = "springs"; ///< the energy: two-sided harmonic springs
    std::string boundary = "pbc";
};

/// Writes network `n` into group `path` of `file` (created; must not exist yet).
template <int D>
void write_network(h5_file& file, const std::string& path, const spring_network<D, double>& n) {
    h5_group g = file.require_group(path);
    g.set_attribute("model", std::string(model::spring_network_model::record));
    g.set_attribute("dimension", std::int64_t(D));
    g.set_attribute("n_nodes", std::int64_t(n.size()));
    g.set_attribute("granvox_version", version_string);
    const Eigen::Matrix<double, Eigen::Dynamic, D> pos = n.nodes.transpose();
    g.write_dataset("positions", pos);
    g.write_dataset("cell", n.cell.cell());
    const auto m = Eigen::Index(n.bonds.size());
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, 2> ends(m, 2);
    Eigen::Matrix<std::int64_t, Eigen::Dynamic, D> images(m, D);
    Eigen::Matrix<double, Eigen::Dynamic, 1> rest(m), k(m);
    for (Eigen::Index b = 0; b < m; ++b) {
        const auto& bd = n.bonds[std::size_t(b)];
        ends(b, 0) = bd.i;
        ends(b, 1) = bd.j;
        for (int a = 0; a < D; ++a)
            images(b, a) = bd.image[a];
        rest[b] = bd.rest;
        k[b] = bd.stiffness;
    }
    g.write_dataset("bonds", ends);
    g.write_dataset("images", images);
    g.write_dataset("rest_length", rest);
    g.write_dataset("stiffness", k);
    g.require_group("results");
}

/// Reads the spring network in group `path`; throws input_error naming the dataset and entry
/// that is missing or wrong (non-finite positions or cell, a cell with det <= 0, bond tables of
/// different lengths, a node index out of range, a rest length < 0, a stiffness <= 0, a bond of
/// a node to itself without an image).
template <int D>
network_record<D> read_network(const h5_file& file, const std::string& path) {
    const h5_group g = file.open_group(path);
    const std::string where = "network '" + path + "'";
    if (g.attribute_int64("dimension") != D)
        throw input_error(file.file_name(), where + " has dimension " +
                                                std::to_string(g.attribute_int64("dimension")) +
                                                ", expected " + std::to_string(D));
    network_record<D> r;
    const auto pos = g.read_matrix<double, Eigen::Dynamic, D>("positions");
    detail::require_finite(file, path, "positions", pos);
    if (pos.rows() < 1)
        throw input_error(file.file_name(), where + " has no nodes");
    if (g.has_attribute("n_nodes") && g.attribute_int64("n_nodes") != pos.rows())
        throw input_error(file.file_name(), where + ": attribute n_nodes " +
                                                std::to_string(g.attribute_int64("n_nodes")) +
                                                " for " + std::to_string(pos.rows()) +
                                                " positions");
    r.network.nodes = pos.transpose();
    const mat<D, double> cell = g.read_matrix<double, D, D>("cell");
    detail::require_finite(file, path, "cell", cell);
    if (!(cell.determinant() > 0))
        throw input_error(file.file_name(), where + ": cell with det <= 0");
    r.network.cell = periodic<D, double>(cell);
    const auto ends = g.read_matrix<std::int64_t, Eigen::Dynamic, 2>("bonds");
    const auto images = g.read_matrix<std::int64_t, Eigen::Dynamic, D>("images");
    const auto rest = g.read_matrix<double, Eigen::Dynamic, 1>("rest_length");
    const auto k = g.read_matrix<double, Eigen::Dynamic, 1>("stiffness");
    const Eigen::Index m = ends.rows();
    if (images.rows() != m || rest.size() != m || k.size() != m)
        throw input_error(file.file_name(),
                          where +
                              ": 'bonds', 'images', 'rest_length' and 'stiffness' need one "
                              "row per bond (" +
                              std::to_string(m) + ", " + std::to_string(images.rows()) + ", " +
                              std::to_string(rest.size()) + ", " + std::to_string(k.size()) + ")");
    detail::require_finite(file, path, "rest_length", rest);
    detail::require_finite(file, path, "stiffness", k, true);
    const std::int64_t n = pos.rows();
    for (Eigen::Index b = 0; b < m; ++b) {
        const std::string row = where + ": bond " + std::to_string(b) + " ";
        if (ends(b, 0) < 0 || ends(b, 0) >= n || ends(b, 1) < 0 || ends(b, 1) >= n)
            throw input_error(file.file_name(),
                              row + "names a node outside 0 .. " + std::to_string(n - 1));
        if (rest[b] < 0)
            throw input_error(file.file_name(), row + "has a negative rest length");
        bond<D, double> bd;
        bd.i = int(ends(b, 0));
        bd.j = int(ends(b, 1));
        for (int a = 0; a < D; ++a) {
            if (images(b, a) < -1'000'000 || images(b, a) > 1'000'000)
                throw input_error(file.file_name(), row + "has an image shift beyond 10^6 cells");
            bd.image[a] = int(images(b, a));
        }
        if (bd.i == bd.j && bd.image.isZero())
            throw input_error(file.file_name(), row + "joins a node to itself");
        bd.rest = rest[b];
        bd.stiffness = k[b];
        r.network.bonds.push_back(bd);
    }
    return r;
}

} // namespace granvox::io
