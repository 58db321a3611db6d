/// @file foreign_frame.hpp  What granvox's packing record shares with other codes' formats
/// (LAMMPS, HOOMD-blue's GSD, extended XYZ): the cell in the upper-triangular frame both LAMMPS
/// and HOOMD require, the grain sizes as particle types, and the record of a packing brought in.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/dimension.hpp"
#include "granvox/io/error.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/potential/names.hpp"

namespace granvox::io {

/// A periodic cell H (lattice vectors as columns) as R = Q^T H, upper triangular with a positive
/// diagonal (a along x, b in the xy plane): LAMMPS's triclinic box (lx = R00, xy = R01, ly = R11,
/// xz = R02, yz = R12, lz = R22) and HOOMD's (tilts xy = R01/R11, ...). A cell that is already
/// upper triangular with a positive diagonal is taken as it is (Q = I, no rounding); any other
/// is rotated by Q from its QR decomposition, and the grains with it.
template <int D>
struct upright_cell {
    mat<D, double> R = mat<D, double>::Identity();
    mat<D, double> Q = mat<D, double>::Identity();
    bool rotated = false;

    explicit upright_cell(const mat<D, double>& H) {
        bool upright = true;
        for (int a = 0; a < D; ++a) {
            upright = upright && H(a, a) > 0;
            for (int b = 0; b < a; ++b)
                upright = upright && H(a, b) == 0;
        }
        if (upright) {
            R = H;
            return;
        }
        const Eigen::HouseholderQR<mat<D, double>> qr(H);
        R = qr.matrixQR().template triangularView<Eigen::Upper>();
        Q = qr.householderQ();
        for (int a = 0; a < D; ++a)
            if (R(a, a) < 0) { // H = (Q S)(S R) with S = diag(+-1): a positive diagonal
                R.row(a) *= -1;
                Q.col(a) *= -1;
            }
        rotated = true;
    }
    /// A grain position x in the upright frame (Q^T x; x itself when not rotated).
    [[nodiscard]] vec<D, double> operator()(const vec<D, double>& x) const {
        return rotated ? vec<D, double>(Q.transpose() * x) : x;
    }
};

/// The grain sizes of a packing as particle types: the distinct radii, smallest first, and the
/// 0-based type of each grain; type names "S" and "L" for a bidisperse packing (as granvox's
/// extended XYZ always named them), "A" for one size, "T1", "T2", ... for more.
struct grain_sizes {
    std::vector<double> radii;
    std::vector<int> type;

    explicit grain_sizes(const Eigen::VectorXd& r) {
        radii.assign(r.data(), r.data() + r.size());
        std::sort(radii.begin(), radii.end());
        radii.erase(std::unique(radii.begin(), radii.end()), radii.end());
        type.reserve(std::size_t(r.size()));
        for (Eigen::Index k = 0; k < r.size(); ++k)
            type.push_back(int(std::lower_bound(radii.begin(), radii.end(), r[k]) - radii.begin()));
    }
    [[nodiscard]] std::string name(int t) const {
        if (radii.size() == 1)
            return "A";
        if (radii.size() == 2)
            return t == 0 ? "S" : "L";
        return "T" + std::to_string(t + 1);
    }
};

/// Throws input_error unless the packing of file `path` has dimension `expected` (`found`).
inline void require_dimension(int found, int expected, const std::string& path) {
    if (found != expected)
        throw input_error(path, "holds a " + std::to_string(found) + "D packing, not " +
                                    std::to_string(expected) + "D");
}

/// Throws input_error unless `rec` is a periodic packing: the formats of other codes carry no
/// granvox walls (`format` names the one refused; extended XYZ shows walls, but cannot bring
/// them back).
template <int D>
void require_periodic(const packing_record<D, double>& rec, const std::string& file,
                      const std::string& format) {
    if (rec.boundary != "pbc")
        throw output_error(file, format + " carries periodic packings only, and this one has '" +
                                     rec.boundary +
                                     "' walls (their mesh and vertices stay in the HDF5 record; "
                                     "extxyz shows them in OVITO)");
}

/// The contact law of a packing read from a file: the one the file names (`named`; "" where the
/// format has no place for it), else the one asked for (`asked`: the CLI's --potential, Python's
/// potential=), else harmonic. Throws input_error for a name granvox does not know or one that
/// contradicts the file's.
inline std::string imported_potential(const std::string& named, const std::string& asked,
                                      const std::string& file) {
    if (!named.empty() && !names_potential(named))
        throw input_error(file, "names the potential '" + named +
                                    "', which granvox does not have (expected " +
                                    potential_choices() + ")");
    if (!named.empty() && !asked.empty() && asked != named)
        throw input_error(file,
                          "names the potential '" + named + "', not {potential} '" + asked + "'");
    return !named.empty() ? named : !asked.empty() ? asked : "harmonic";
}

/// The record of a periodic packing brought in from another code's file: grains (unwrapped
/// positions, one per column), radii and cell, the potential (imported_potential), nothing
/// measured yet. Throws input_error for no grains, a radius <= 0, a coordinate or cell entry
/// that is not finite, or a cell without positive volume.
template <int D>
packing_record<D, double> imported_record(Eigen::Matrix<double, D, Eigen::Dynamic> positions,
                                          Eigen::VectorXd radius, const mat<D, double>& cell,
                                          const std::string& format, const std::string& file,
                                          const std::string& potential) {
    if (radius.size() < 1)
        throw input_error(file, "no grains");
    for (Eigen::Index k = 0; k < radius.size(); ++k) {
        if (!(radius[k] > 0) || !std::isfinite(radius[k]))
            throw input_error(file, "grain " + std::to_string(k + 1) +
                                        " has a radius that is not positive and finite (" +
                                        std::to_string(radius[k]) + ")");
        if (!positions.col(k).allFinite())
            throw input_error(file, "grain " + std::to_string(k + 1) +
                                        " has a coordinate that is not finite");
    }
    if (!cell.allFinite() || !(cell.determinant() > 0))
        throw input_error(file, "the periodic box is not finite with a positive volume");
    packing_record<D, double> rec;
    rec.positions = std::move(positions);
    rec.radius = std::move(radius);
    rec.cell = cell;
    rec.potential = potential;
    rec.protocol_name = "imported from " + format;
    return rec;
}

} // namespace granvox::io
