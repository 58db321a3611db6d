/// @file packing.hpp  Storage of a packing in HDF5 (schema in docs/FORMAT.md, read back bit for
/// bit) and export to extended XYZ for OVITO.
#pragma once

#include <cstdint>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <string>

#include <Eigen/Dense>

#include "granvox/core/dimension.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/version.hpp"

namespace granvox::io {

/// One packing: its state, how it was made, and what was measured on it.
template <int D, class T = double>
struct packing_record {
    Eigen::Matrix<T, D, Eigen::Dynamic> positions; ///< unwrapped grain centres, one per column
    Eigen::Matrix<T, Eigen::Dynamic, 1> radius;
    mat<D, T> cell = mat<D, T>::Identity(); ///< lattice vectors as columns (PBC)
    std::string boundary = "pbc";
    std::string potential = "harmonic";
    std::uint64_t seed = 0;
    std::map<std::string, double> protocol; ///< protocol parameters by name
    std::map<std::string, double> results;  ///< measured scalars by name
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
    h5_group prm = g.require_group("protocol_parameters");
    for (const auto& [k, v] : p.protocol)
        prm.set_attribute(k, v);
    h5_group res = g.require_group("results");
    for (const auto& [k, v] : p.results)
        res.set_attribute(k, v);
}

/// Reads the packing stored in group `path`; throws input_error naming what is missing or wrong.
template <int D, class T>
packing_record<D, T> read_packing(const h5_file& file, const std::string& path) {
    const h5_group g = file.open_group(path);
    if (g.attribute_int64("dimension") != D)
        throw input_error(file.file_name(), "packing '" + path + "' has dimension " +
                                                std::to_string(g.attribute_int64("dimension")) +
                                                ", expected " + std::to_string(D));
    packing_record<D, T> p;
    const auto pos = g.read_matrix<T, Eigen::Dynamic, D>("positions");
    p.positions = pos.transpose();
    p.radius = g.read_matrix<T, Eigen::Dynamic, 1>("radius");
    if (p.radius.size() != p.positions.cols())
        throw input_error(file.file_name(),
                          "packing '" + path + "': " + std::to_string(p.radius.size()) +
                              " radii for " + std::to_string(p.positions.cols()) + " grains");
    p.cell = g.read_matrix<T, D, D>("cell");
    p.boundary = g.attribute_string("boundary");
    p.potential = g.attribute_string("potential");
    p.seed = std::uint64_t(g.attribute_int64("seed"));
    p.protocol_name = g.attribute_string("protocol");
    p.library_version = g.attribute_string("granvox_version");
    const h5_group prm = g.open_group("protocol_parameters");
    for (const auto& k : prm.attribute_names())
        p.protocol[k] = prm.attribute_double(k);
    const h5_group res = g.open_group("results");
    for (const auto& k : res.attribute_names())
        p.results[k] = res.attribute_double(k);
    return p;
}

/// Writes extended XYZ (OVITO reads Lattice, Properties and pbc): species S (small) / L
/// (large: radius above the smallest), wrapped positions, radius. 2D packings get z = 0 and a
/// unit third lattice vector with pbc="T T F".
template <int D, class T>
void write_extxyz(const std::string& path, const packing_record<D, T>& p) {
    std::ofstream out(path);
    if (!out)
        throw output_error(path, "cannot open for writing");
    out << std::setprecision(std::numeric_limits<double>::max_digits10);
    const Eigen::Index n = p.radius.size();
    const T rmin = n ? p.radius.minCoeff() : T(0);
    Eigen::Matrix3d lat = Eigen::Matrix3d::Identity();
    lat.topLeftCorner<D, D>() = p.cell.template cast<double>();
    out << n << "\nLattice=\"";
    for (int c = 0; c < 3; ++c)
        for (int a = 0; a < 3; ++a)
            out << lat(a, c) << (c == 2 && a == 2 ? "" : " ");
    out << "\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T " << (D == 3 ? "T" : "F")
        << "\"\n";
    const mat<D, T> inv = p.cell.inverse();
    for (Eigen::Index k = 0; k < n; ++k) {
        vec<D, T> s = inv * p.positions.col(k);
        for (int a = 0; a < D; ++a) {
            using std::floor;
            s[a] -= floor(s[a]);
        }
        const vec<D, T> r = p.cell * s;
        out << (p.radius[k] > rmin ? "L" : "S");
        for (int a = 0; a < 3; ++a)
            out << ' ' << (a < D ? double(r[a]) : 0.0);
        out << ' ' << double(p.radius[k]) << '\n';
    }
    if (!out)
        throw output_error(path, "write failed");
}

} // namespace granvox::io
