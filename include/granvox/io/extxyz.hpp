/// @file extxyz.hpp  Extended XYZ (OVITO, ASE): a packing written with its cell (Lattice=,
/// pbc=), grain types and radii, and a periodic packing read back bit for bit.
#pragma once

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "granvox/io/error.hpp"
#include "granvox/io/foreign_frame.hpp"
#include "granvox/io/matrix_lines.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/io/text_lines.hpp"

namespace granvox::io {

/// Writes extended XYZ: one frame, columns type (S small, L large, as grain_sizes names them),
/// pos and radius; the comment line has Lattice (the cell's vectors a, b, c), pbc and the
/// potential. Positions are the record's (unwrapped: OVITO's "Wrap at periodic boundaries" or
/// ASE's Atoms.wrap() shows them in the cell), printed with 17 digits, so read_extxyz returns
/// them bit for bit. 2D packings get z = 0 and a unit third lattice vector with pbc="T T F".
/// Walled packings: the Lattice is the voxel at rest with pbc="F F F", and every wall vertex
/// follows as a particle of type V and radius 0, so OVITO shows the voxel as it is (such a file
/// is for looking at: read_extxyz refuses it, the mesh is not in it).
template <int D, class T>
void write_extxyz(const std::string& path, const packing_record<D, T>& p) {
    text_output file(path);
    auto& out = *file;
    const Eigen::Index n = p.radius.size();
    const grain_sizes sizes(p.radius.template cast<double>());
    Eigen::Matrix3d lat = Eigen::Matrix3d::Identity();
    lat.topLeftCorner<D, D>() = p.cell.template cast<double>();
    const bool walls = p.boundary != "pbc";
    const Eigen::Index nv = walls ? p.vertices.cols() : 0;
    out << n + nv << "\nLattice=\"";
    for (int c = 0; c < 3; ++c)
        for (int a = 0; a < 3; ++a)
            out << lat(a, c) << (c == 2 && a == 2 ? "" : " ");
    out << "\" Properties=type:S:1:pos:R:3:radius:R:1 pbc=\""
        << (walls    ? "F F F"
            : D == 3 ? "T T T"
                     : "T T F")
        << "\" potential=" << p.potential << "\n";
    for (Eigen::Index k = 0; k < n; ++k) {
        out << sizes.name(sizes.type[std::size_t(k)]);
        for (int a = 0; a < 3; ++a)
            out << ' ' << (a < D ? double(p.positions(a, k)) : 0.0);
        out << ' ' << double(p.radius[k]) << '\n';
    }
    for (Eigen::Index k = 0; k < nv; ++k) {
        out << 'V';
        for (int a = 0; a < 3; ++a)
            out << ' ' << (a < D ? double(p.vertices(a, k)) : 0.0);
        out << " 0\n";
    }
    file.close(); // the last block reaches the file here: a full disk shows here
}

namespace detail {

/// The key=value pairs of an extended XYZ comment line (values in double quotes may hold
/// spaces; a bare key is "T").
inline std::map<std::string, std::string> extxyz_keys(const std::string& line,
                                                      const text_lines& in) {
    std::map<std::string, std::string> keys;
    std::size_t k = 0;
    while (k < line.size()) {
        while (k < line.size() && (line[k] == ' ' || line[k] == '\t' || line[k] == '\r'))
            ++k;
        if (k == line.size())
            break;
        const std::size_t start = k;
        while (k < line.size() && line[k] != '=' && line[k] != ' ' && line[k] != '\t')
            ++k;
        std::string key = line.substr(start, k - start), value = "T";
        if (k < line.size() && line[k] == '=') {
            ++k;
            if (k < line.size() && line[k] == '"') {
                const std::size_t close = line.find('"', k + 1);
                if (close == std::string::npos)
                    in.fail("the value of '" + key + "' has no closing quote");
                value = line.substr(k + 1, close - k - 1);
                k = close + 1;
            } else {
                const std::size_t begin = k;
                while (k < line.size() && line[k] != ' ' && line[k] != '\t' && line[k] != '\r')
                    ++k;
                value = line.substr(begin, k - begin);
            }
        }
        keys[key] = value;
    }
    return keys;
}

/// One column of an extended XYZ frame: its first field and its width.
struct extxyz_column {
    std::size_t first = 0, count = 0;
    char type = 'R';
};

} // namespace detail

/// The frame of an extended XYZ file as read: dimension (from pbc: "T T F" is 2D), cell, and the
/// grains' types, positions and radii.
struct extxyz_frame {
    int dim = 3;
    Eigen::Matrix3d lattice = Eigen::Matrix3d::Identity();
    std::vector<std::string> type;
    Eigen::Matrix3Xd positions;
    Eigen::VectorXd radius;
    std::string potential;
};

namespace detail {

/// Reads the frame whose count line is `count_line` from `in` (extended XYZ, as
/// read_extxyz_frame describes it).
inline extxyz_frame read_extxyz_one(text_lines& in, const std::string& count_line) {
    const auto count = words_of(count_line);
    if (count.size() != 1)
        in.fail("the first line of a frame must hold the number of particles alone");
    const std::int64_t n = in.integer(count[0], "the number of particles");
    if (n < 1)
        in.fail("the number of particles must be at least 1");
    const auto keys = extxyz_keys(in.expect("the comment line"), in);
    extxyz_frame f;
    const auto lattice = keys.find("Lattice");
    if (lattice == keys.end())
        in.fail("no Lattice=\"...\": a periodic packing needs its cell");
    const auto lv = words_of(lattice->second);
    if (lv.size() != 9)
        in.fail("Lattice must hold 9 numbers (a, b, c), found " + std::to_string(lv.size()));
    for (int c = 0; c < 3; ++c)
        for (int a = 0; a < 3; ++a)
            f.lattice(a, c) = in.real(lv[std::size_t(3 * c + a)], "a Lattice entry");
    const auto pbc = keys.find("pbc");
    const std::string periodic = pbc == keys.end() ? "T T T" : pbc->second;
    if (periodic == "T T F")
        f.dim = 2;
    else if (periodic != "T T T")
        in.fail("pbc=\"" + periodic +
                "\": granvox reads periodic packings (\"T T T\", or \"T T F\" in 2D); a file "
                "with walls (\"F F F\") holds their vertices but not their mesh: read its HDF5 "
                "record");
    if (const auto pot = keys.find("potential"); pot != keys.end())
        f.potential = pot->second;
    const auto props = keys.find("Properties");
    if (props == keys.end())
        in.fail("no Properties=...: need the columns pos:R:3 and radius:R:1");
    std::map<std::string, extxyz_column> columns;
    std::size_t fields = 0;
    {
        std::vector<std::string> parts;
        std::string part;
        for (const char c : props->second + ":") {
            if (c == ':') {
                parts.push_back(part);
                part.clear();
            } else {
                part += c;
            }
        }
        if (parts.size() % 3 != 0)
            in.fail("Properties must be name:type:count triples");
        for (std::size_t k = 0; k < parts.size(); k += 3) {
            const std::int64_t width = in.integer(parts[k + 2], "a Properties count");
            if (width < 1 || width > 1000 || parts[k + 1].size() != 1)
                in.fail("Properties entry '" + parts[k] + "' has a bad type or count");
            columns[parts[k]] = {fields, std::size_t(width), parts[k + 1][0]};
            fields += std::size_t(width);
        }
    }
    const auto column = [&](const std::string& name, std::size_t width) {
        const auto c = columns.find(name);
        if (c == columns.end() || c->second.count != width || c->second.type != 'R')
            in.fail("Properties has no column " + name + ":R:" + std::to_string(width));
        return c->second.first;
    };
    const std::size_t pos = column("pos", 3), rad = column("radius", 1);
    std::size_t type_col = fields;
    for (const char* name : {"type", "species"})
        if (const auto c = columns.find(name); c != columns.end() && c->second.type == 'S')
            type_col = c->second.first;
    // Grown line by line: a count beyond the file's lines ends at its end, not in the allocator.
    std::vector<double> xs, rs;
    for (std::int64_t k = 0; k < n; ++k) {
        const auto w = words_of(in.expect(std::to_string(n) + " particle lines"));
        if (w.size() != fields)
            in.fail("expected " + std::to_string(fields) + " fields, found " +
                    std::to_string(w.size()));
        for (int a = 0; a < 3; ++a)
            xs.push_back(in.real(w[pos + std::size_t(a)], "a coordinate"));
        rs.push_back(in.real(w[rad], "the radius"));
        const std::string type = type_col < fields ? w[type_col] : "";
        if (type == "V" && rs.back() == 0)
            in.fail("a wall vertex (type V, radius 0): this file shows a walled packing, whose "
                    "mesh it does not hold: read its HDF5 record");
        if (!(rs.back() > 0))
            in.fail("the radius must be positive");
        if (f.dim == 2 && xs.back() != 0)
            in.fail("pbc=\"T T F\" (2D) but z is not 0");
        f.type.push_back(type);
    }
    f.positions = Eigen::Map<const Eigen::Matrix3Xd>(xs.data(), 3, n);
    f.radius = Eigen::Map<const Eigen::VectorXd>(rs.data(), n);
    if (f.dim == 2 && (f.lattice(2, 0) != 0 || f.lattice(2, 1) != 0 || f.lattice(0, 2) != 0 ||
                       f.lattice(1, 2) != 0))
        throw input_error(in.name(), "a 2D packing (pbc=\"T T F\") needs a and b in the xy "
                                     "plane and c along z");
    return f;
}

} // namespace detail

/// Reads frame `frame` (0-based; -1 the last) of extended XYZ file `path`: it needs Lattice, and
/// Properties with pos (R:3) and radius (R:1) columns (any others are passed over); pbc "T T T"
/// (or none) is a 3D periodic packing, "T T F" a 2D one (z = 0, third lattice vector along z).
/// Throws input_error naming the line for anything else.
inline extxyz_frame read_extxyz_frame(const std::string& path, long frame = -1) {
    input_file file(path);
    text_lines in(file.stream(), file.name());
    return chosen_frame(in, frame, [](text_lines& t, const std::string& first) {
        return detail::read_extxyz_one(t, first);
    });
}

/// The packing of an extended XYZ frame (read_extxyz_frame) as a record of dimension D, its
/// potential the file's or `potential` (imported_potential).
template <int D>
packing_record<D, double> record_of(const extxyz_frame& f, const std::string& path,
                                    const std::string& potential = "") {
    require_dimension(f.dim, D, path);
    return imported_record<D>(f.positions.topRows<D>(), f.radius, f.lattice.topLeftCorner<D, D>(),
                              "extxyz", path, imported_potential(f.potential, potential, path));
}

} // namespace granvox::io
