/// @file lammps.hpp  LAMMPS files: a periodic packing as a data file (atom_style sphere) and as a
/// dump frame, both read back bit for bit, and the input script that runs the packing in LAMMPS
/// with granvox's contact law as a `pair_style table` (one table per pair of grain sizes).
///
///   granvox convert --in p.h5 --out p.data      # p.data, and p.in + p.table beside it
///   lmp -in p.in                                # prints granvox's energy and pressure
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "granvox/io/error.hpp"
#include "granvox/io/foreign_frame.hpp"
#include "granvox/io/matrix_lines.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/io/text_lines.hpp"
#include "granvox/potential/names.hpp"
#include "granvox/version.hpp"

namespace granvox::io {

namespace detail {

/// The upright cell R (3 x 3, 2D: unit z) as LAMMPS's box lengths and tilts, origin 0.
struct lammps_box {
    Eigen::Matrix3d cell = Eigen::Matrix3d::Identity(); ///< a, b, c as columns, upper triangular
    Eigen::Vector3d lo = Eigen::Vector3d::Zero();
    [[nodiscard]] bool tilted() const {
        return cell(0, 1) != 0 || cell(0, 2) != 0 || cell(1, 2) != 0;
    }
};

template <int D>
lammps_box lammps_box_of(const mat<D, double>& R) {
    lammps_box b;
    b.cell.topLeftCorner<D, D>() = R;
    if constexpr (D == 2)
        b.lo[2] = -0.5; // LAMMPS's 2D box: z = 0 inside a unit slab
    return b;
}

/// The grains of record `p` in the upright frame (2D: z = 0), 3 x N.
template <int D>
Eigen::Matrix3Xd upright_positions(const packing_record<D, double>& p, const upright_cell<D>& up) {
    Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, p.positions.cols());
    for (Eigen::Index k = 0; k < p.positions.cols(); ++k)
        x.col(k).head<D>() = up(p.positions.col(k));
    return x;
}

/// What the LAMMPS writers share: periodic packing `p` (require_periodic names `what`) in
/// LAMMPS's upright frame, its box, its grain sizes as atom types and its grains (3 x N).
template <int D>
struct lammps_view {
    upright_cell<D> up;
    lammps_box box;
    grain_sizes sizes;
    Eigen::Matrix3Xd x;
    lammps_view(const packing_record<D, double>& p, const std::string& path,
                const std::string& what)
        : up((require_periodic(p, path, what), p.cell)), box(lammps_box_of<D>(up.R)),
          sizes(p.radius), x(upright_positions(p, up)) {}
};

/// The title of granvox's LAMMPS files: what read_lammps_data_frame takes back (the dimension
/// and the potential).
template <int D>
std::string lammps_title(const packing_record<D, double>& p) {
    return "granvox " + std::string(version_string) + " packing: dimension=" + std::to_string(D) +
           " potential=" + p.potential;
}

/// The value of "key=" (a word of its own) in a title line, or "".
inline std::string title_value(const std::string& title, const std::string& key) {
    std::size_t at = title.find(key + "=");
    while (at != std::string::npos && at > 0 && title[at - 1] != ' ' && title[at - 1] != '\t')
        at = title.find(key + "=", at + 1);
    if (at == std::string::npos)
        return "";
    const std::size_t begin = at + key.size() + 1;
    const std::size_t end = title.find_first_of(" \t\r", begin);
    return title.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

/// A LAMMPS box read back as a record's cell and origin; its dimension the one granvox's title
/// names, else 2 when every grain has z = 0 and c is along z (LAMMPS's 2D box), else 3.
struct lammps_frame {
    Eigen::Matrix3d cell = Eigen::Matrix3d::Identity();
    Eigen::Vector3d lo = Eigen::Vector3d::Zero();
    Eigen::Matrix3Xd positions; ///< absolute, unwrapped
    Eigen::VectorXd radius;
    std::string potential;
    int named_dimension = 0; ///< the title's dimension= (0: none)
    [[nodiscard]] int dimension() const {
        if (named_dimension != 0)
            return named_dimension;
        if (cell(0, 2) != 0 || cell(1, 2) != 0)
            return 3;
        for (Eigen::Index k = 0; k < positions.cols(); ++k)
            if (positions(2, k) != 0)
                return 3;
        return 2;
    }
};

template <int D>
packing_record<D, double> record_of_lammps(const lammps_frame& f, const std::string& format,
                                           const std::string& path, const std::string& potential) {
    require_dimension(f.dimension(), D, path);
    if (D == 2 && (f.cell(0, 2) != 0 || f.cell(1, 2) != 0 ||
                   (f.positions.cols() > 0 && f.positions.row(2).cwiseAbs().maxCoeff() != 0)))
        throw input_error(path, "a 2D packing needs z = 0 for every grain and no xz, yz tilt");
    Eigen::Matrix<double, D, Eigen::Dynamic> x(D, f.positions.cols());
    for (Eigen::Index k = 0; k < x.cols(); ++k)
        x.col(k) = (f.positions.col(k) - f.lo).head<D>();
    return imported_record<D>(std::move(x), f.radius, f.cell.topLeftCorner<D, D>(), format, path,
                              imported_potential(f.potential, potential, path));
}

} // namespace detail

/// Writes periodic packing `p` as a LAMMPS data file (atom_style sphere: id type diameter density
/// x y z; types by grain size, grain_sizes' order; density 1). The cell goes into LAMMPS's
/// upright frame (upright_cell: as it is when upper triangular, else the packing is rotated);
/// positions are the record's unwrapped ones (read_data wraps them), with 17 digits, so
/// read_lammps_data_frame returns them bit for bit. Walls are refused (require_periodic).
template <int D>
void write_lammps_data(const std::string& path, const packing_record<D, double>& p) {
    const detail::lammps_view<D> v(p, path, "a LAMMPS data file");
    const grain_sizes& sizes = v.sizes;
    const detail::lammps_box& box = v.box;
    const Eigen::Matrix3Xd& x = v.x;
    text_output file(path);
    auto& out = *file;
    out << detail::lammps_title(p) << "\n\n"
        << p.radius.size() << " atoms\n"
        << sizes.radii.size() << " atom types\n\n";
    const char* axis[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a)
        out << box.lo[a] << ' ' << box.lo[a] + box.cell(a, a) << ' ' << axis[a] << "lo " << axis[a]
            << "hi\n";
    if (box.tilted())
        out << box.cell(0, 1) << ' ' << box.cell(0, 2) << ' ' << box.cell(1, 2) << " xy xz yz\n";
    out << "\nAtoms # sphere\n\n";
    for (Eigen::Index k = 0; k < x.cols(); ++k)
        out << k + 1 << ' ' << sizes.type[std::size_t(k)] + 1 << ' ' << 2 * p.radius[k] << " 1 "
            << x(0, k) << ' ' << x(1, k) << ' ' << x(2, k) << '\n';
    file.close();
}

/// Writes periodic packing `p` as one frame of a LAMMPS dump (`dump custom` with columns id type
/// radius xu yu zu, the triclinic header when the cell is tilted), bit for bit as
/// write_lammps_data writes it, except a tilted box's lengths, which the dump's bounding box
/// carries to within an ulp.
template <int D>
void write_lammps_dump(const std::string& path, const packing_record<D, double>& p) {
    const detail::lammps_view<D> v(p, path, "a LAMMPS dump");
    const grain_sizes& sizes = v.sizes;
    const detail::lammps_box& box = v.box;
    const Eigen::Matrix3Xd& x = v.x;
    text_output file(path);
    auto& out = *file;
    out << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n" << x.cols() << "\nITEM: BOX BOUNDS ";
    const Eigen::Matrix3d& c = box.cell;
    if (box.tilted()) {
        const double xy = c(0, 1), xz = c(0, 2), yz = c(1, 2);
        out << "xy xz yz pp pp pp\n"
            << box.lo[0] + std::min({0.0, xy, xz, xy + xz}) << ' '
            << box.lo[0] + c(0, 0) + std::max({0.0, xy, xz, xy + xz}) << ' ' << xy << '\n'
            << box.lo[1] + std::min(0.0, yz) << ' ' << box.lo[1] + c(1, 1) + std::max(0.0, yz)
            << ' ' << xz << '\n'
            << box.lo[2] << ' ' << box.lo[2] + c(2, 2) << ' ' << yz << '\n';
    } else {
        out << "pp pp pp\n";
        for (int a = 0; a < 3; ++a)
            out << box.lo[a] << ' ' << box.lo[a] + c(a, a) << '\n';
    }
    out << "ITEM: ATOMS id type radius xu yu zu\n";
    for (Eigen::Index k = 0; k < x.cols(); ++k)
        out << k + 1 << ' ' << sizes.type[std::size_t(k)] + 1 << ' ' << p.radius[k] << ' '
            << x(0, k) << ' ' << x(1, k) << ' ' << x(2, k) << '\n';
    file.close();
}

namespace detail {

/// Grains in the order of their ids (each once; gaps, as after LAMMPS's delete_atoms, allowed),
/// from the values read in file order (xs: 3 per grain, rs: 1), or input_error.
inline void order_by_id(lammps_frame& f, const std::vector<std::int64_t>& id,
                        const std::vector<double>& xs, const std::vector<double>& rs,
                        const std::string& path) {
    const auto n = Eigen::Index(id.size());
    std::vector<std::size_t> order(id.size());
    for (std::size_t k = 0; k < order.size(); ++k)
        order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
    for (std::size_t k = 1; k < order.size(); ++k)
        if (id[order[k]] == id[order[k - 1]])
            throw input_error(path, "atom id " + std::to_string(id[order[k]]) + " is given twice");
    f.positions.resize(3, n);
    f.radius.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const std::size_t k = order[std::size_t(i)];
        f.positions.col(i) = Eigen::Vector3d(xs[3 * k], xs[3 * k + 1], xs[3 * k + 2]);
        f.radius[i] = rs[k];
    }
}

} // namespace detail

/// Reads a LAMMPS data file of atom_style sphere (its Atoms section: id type diameter density x y
/// z, with or without the image flags ix iy iz, which unwrap the positions); other sections are
/// passed over. The potential is the one granvox's title names, else empty (the caller's choice).
inline detail::lammps_frame read_lammps_data_frame(const std::string& path) {
    input_file file(path);
    text_lines in(file.stream(), file.name());
    detail::lammps_frame f;
    {
        const std::string title = in.expect("the title line");
        f.potential = detail::title_value(title, "potential");
        const std::string dim = detail::title_value(title, "dimension");
        if (dim == "2" || dim == "3")
            f.named_dimension = dim[0] - '0';
    }
    std::int64_t atoms = -1;
    double tilt[3] = {0, 0, 0};
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    bool seen[3] = {false, false, false};
    std::string line;
    // The header: "<numbers> <keywords>" lines until the first section name.
    std::string section;
    while (in.next(line)) {
        const std::string body = line.substr(0, line.find('#'));
        const auto w = words_of(body);
        if (w.empty())
            continue;
        if (std::isalpha(static_cast<unsigned char>(w[0][0]))) {
            section = std::string(w[0]);
            if (line.find('#') != std::string::npos)
                section += " #" + line.substr(line.find('#') + 1);
            break;
        }
        const auto has = [&](std::size_t k, std::string_view a) {
            return w.size() > k && w[k] == a;
        };
        if (w.size() == 2 && has(1, "atoms")) {
            atoms = in.integer(w[0], "the number of atoms");
        } else if (w.size() == 4 && (has(2, "xlo") || has(2, "ylo") || has(2, "zlo"))) {
            const int a = w[2][0] - 'x';
            lo[a] = in.real(w[0], "a box bound");
            hi[a] = in.real(w[1], "a box bound");
            seen[a] = true;
        } else if (w.size() == 6 && has(3, "xy")) {
            for (int k = 0; k < 3; ++k)
                tilt[k] = in.real(w[std::size_t(k)], "a tilt factor");
        } // other counts (atom types, bonds, ...) are not needed
    }
    if (atoms < 1)
        throw input_error(in.name(), "no '<N> atoms' line with N >= 1 in the header");
    if (!seen[0] || !seen[1] || !seen[2])
        throw input_error(in.name(), "the header needs the box bounds xlo xhi, ylo yhi, zlo zhi");
    for (int a = 0; a < 3; ++a) {
        f.lo[a] = lo[a];
        f.cell(a, a) = hi[a] - lo[a];
    }
    f.cell(0, 1) = tilt[0];
    f.cell(0, 2) = tilt[1];
    f.cell(1, 2) = tilt[2];
    // The sections: a name line, a blank line, rows until the next name.
    bool found_atoms = false;
    while (!section.empty()) {
        const std::string name = section.substr(0, section.find(' '));
        section.clear();
        if (name == "Atoms") {
            if (found_atoms)
                in.fail("a second Atoms section");
            found_atoms = true;
            const auto hash = line.find('#');
            const auto comment = hash == std::string::npos ? std::vector<std::string>{}
                                                           : words_of(line.substr(hash + 1));
            const std::string style = comment.empty() ? "" : comment[0];
            if (!style.empty() && style != "sphere")
                in.fail("atom_style '" + style +
                        "': granvox reads atom_style sphere (id type diameter density x y z), "
                        "the style that carries each grain's size");
            // Grown line by line: a count beyond the file's lines ends at its end.
            std::vector<std::int64_t> id;
            std::vector<double> xs, rs;
            std::int64_t k = 0;
            while (k < atoms) {
                line = in.expect(std::to_string(atoms) + " lines of Atoms");
                const auto w = words_of(line.substr(0, line.find('#')));
                if (w.empty())
                    continue;
                if (w.size() != 7 && w.size() != 10)
                    in.fail("an atom_style sphere line has 7 fields (id type diameter density x "
                            "y z) or 10 (with ix iy iz), found " +
                            std::to_string(w.size()));
                id.push_back(in.integer(w[0], "the atom id"));
                rs.push_back(in.real(w[2], "the diameter") / 2);
                Eigen::Vector3d x;
                for (int a = 0; a < 3; ++a)
                    x[a] = in.real(w[std::size_t(4 + a)], "a coordinate");
                if (w.size() == 10)
                    for (int a = 0; a < 3; ++a) {
                        const auto n = double(in.integer(w[std::size_t(7 + a)], "an image flag"));
                        if (n != 0)
                            x += n * f.cell.col(a);
                    }
                xs.insert(xs.end(), x.data(), x.data() + 3);
                ++k;
            }
            detail::order_by_id(f, id, xs, rs, in.name());
        }
        // Pass over the rest of this section, up to the next name line.
        while (in.next(line)) {
            const auto w = words_of(line.substr(0, line.find('#')));
            if (!w.empty() && std::isalpha(static_cast<unsigned char>(w[0][0]))) {
                section = std::string(w[0]);
                break;
            }
        }
    }
    if (!found_atoms)
        throw input_error(in.name(), "no Atoms section");
    return f;
}

namespace detail {

/// The dump frame whose first line, "ITEM: TIMESTEP", is `line` (read_lammps_dump_frame).
inline lammps_frame read_dump_one(text_lines& in, const std::string& line) {
    if (line.rfind("ITEM: TIMESTEP", 0) != 0)
        in.fail("expected 'ITEM: TIMESTEP' (a dump frame starts with it)");
    in.expect("the timestep");
    if (in.expect("ITEM: NUMBER OF ATOMS").rfind("ITEM: NUMBER OF ATOMS", 0) != 0)
        in.fail("expected 'ITEM: NUMBER OF ATOMS'");
    const auto nw = words_of(in.expect("the number of atoms"));
    const std::int64_t n = nw.size() == 1 ? in.integer(nw[0], "the number of atoms") : 0;
    if (n < 1)
        in.fail("the number of atoms must be one integer >= 1");
    const std::string bounds = in.expect("ITEM: BOX BOUNDS");
    if (bounds.rfind("ITEM: BOX BOUNDS", 0) != 0)
        in.fail("expected 'ITEM: BOX BOUNDS'");
    const bool tilted = bounds.find("xy") != std::string::npos;
    const auto bw = words_of(bounds);
    for (std::size_t k = bw.size() - 3; k < bw.size(); ++k)
        if (bw[k] != "pp")
            in.fail("granvox reads periodic boxes (pp pp pp), this one is '" +
                    bounds.substr(std::min<std::size_t>(17, bounds.size())) + "'");
    double b[3][3] = {};
    for (int a = 0; a < 3; ++a) {
        const auto w = words_of(in.expect("the box bounds"));
        if (w.size() != (tilted ? 3u : 2u))
            in.fail("a box bound line has " + std::to_string(tilted ? 3 : 2) + " numbers");
        for (std::size_t k = 0; k < w.size(); ++k)
            b[a][k] = in.real(w[k], "a box bound");
    }
    detail::lammps_frame f;
    const double xy = b[0][2], xz = b[1][2], yz = b[2][2];
    f.lo = {b[0][0] - std::min({0.0, xy, xz, xy + xz}), b[1][0] - std::min(0.0, yz), b[2][0]};
    f.cell(0, 0) = b[0][1] - std::max({0.0, xy, xz, xy + xz}) - f.lo[0];
    f.cell(1, 1) = b[1][1] - std::max(0.0, yz) - f.lo[1];
    f.cell(2, 2) = b[2][1] - f.lo[2];
    f.cell(0, 1) = xy;
    f.cell(0, 2) = xz;
    f.cell(1, 2) = yz;
    const std::string atoms = in.expect("ITEM: ATOMS");
    if (atoms.rfind("ITEM: ATOMS", 0) != 0)
        in.fail("expected 'ITEM: ATOMS'");
    const auto cw = words_of(atoms.substr(11));
    std::map<std::string, std::size_t> col;
    for (std::size_t k = 0; k < cw.size(); ++k)
        col[std::string(cw[k])] = k;
    const auto where = [&](std::initializer_list<const char*> names) -> long {
        for (const char* s : names)
            if (const auto c = col.find(s); c != col.end())
                return long(c->second);
        return -1;
    };
    const long id = where({"id"}), rad = where({"radius"}), dia = where({"diameter"});
    const char* kinds[3][3] = {{"xu", "yu", "zu"}, {"x", "y", "z"}, {"xs", "ys", "zs"}};
    int kind = -1;
    for (int k = 0; k < 3 && kind < 0; ++k)
        if (col.count(kinds[k][0]) && col.count(kinds[k][1]) && col.count(kinds[k][2]))
            kind = k;
    if (id < 0 || (rad < 0 && dia < 0) || kind < 0)
        in.fail("the columns must include id, radius (or diameter) and xu yu zu, x y z or "
                "xs ys zs");
    const bool images = kind > 0 && col.count("ix") && col.count("iy") && col.count("iz");
    std::vector<std::int64_t> ids;
    std::vector<double> xs, rs;
    for (std::int64_t k = 0; k < n; ++k) {
        const auto w = words_of(in.expect(std::to_string(n) + " atom lines"));
        if (w.size() != cw.size())
            in.fail("expected " + std::to_string(cw.size()) + " columns, found " +
                    std::to_string(w.size()));
        ids.push_back(in.integer(w[std::size_t(id)], "the atom id"));
        rs.push_back(rad >= 0 ? in.real(w[std::size_t(rad)], "the radius")
                              : in.real(w[std::size_t(dia)], "the diameter") / 2);
        Eigen::Vector3d x;
        for (int a = 0; a < 3; ++a)
            x[a] = in.real(w[col[kinds[kind][a]]], "a coordinate");
        if (kind == 2)
            x = f.lo + f.cell * x;
        if (images)
            for (int a = 0; a < 3; ++a) {
                const char* flag[3] = {"ix", "iy", "iz"};
                const auto m = double(in.integer(w[col[flag[a]]], "an image flag"));
                if (m != 0)
                    x += m * f.cell.col(a);
            }
        xs.insert(xs.end(), x.data(), x.data() + 3);
    }
    detail::order_by_id(f, ids, xs, rs, in.name());
    return f;
}

} // namespace detail

/// Reads frame `frame` (0-based; -1 the last) of a LAMMPS dump written by `dump custom` with id,
/// radius (or diameter) and positions as xu yu zu (unwrapped), x y z or xs ys zs (the latter two
/// unwrapped by ix iy iz where present); orthogonal or triclinic (xy xz yz) periodic boxes.
inline detail::lammps_frame read_lammps_dump_frame(const std::string& path, long frame = -1) {
    input_file file(path);
    text_lines in(file.stream(), file.name());
    return chosen_frame(in, frame, detail::read_dump_one);
}

/// The most grain sizes write_lammps_input tabulates: a table per pair of sizes, 210 at most.
inline constexpr std::size_t max_lammps_sizes = 20;

/// Throws output_error (naming `file`) for more grain sizes than max_lammps_sizes.
inline void check_lammps_sizes(const grain_sizes& sizes, const std::string& file) {
    if (sizes.radii.size() > max_lammps_sizes)
        throw output_error(file, std::to_string(sizes.radii.size()) +
                                     " grain sizes: granvox's LAMMPS input tabulates each pair of "
                                     "sizes, for at most " +
                                     std::to_string(max_lammps_sizes) +
                                     " sizes (a polydisperse packing goes to lammps-dump or gsd)");
}

/// Writes, beside a data file `data` written by write_lammps_data, the LAMMPS input `input` and
/// the table file `table` that run packing `p` with granvox's contact law: atom types are the
/// grain sizes, and each pair of types (i, j) gets the table GV_i_j of U(r) = U(1 - r/sigma_ij),
/// sigma_ij = R_i + R_j, in `points` rows equally spaced in r^2 from (sigma_ij / 4)^2 to
/// sigma_ij^2, with the exact forces and FPRIME end slopes, read by `pair_style table spline`
/// (cubic splines: measured against granvox in docs/FORMAT.md, near round-off for the harmonic
/// law, coarser for the Hertzian one at small overlaps). `run 0` then prints "granvox energy E
/// pressure P", the energy (units of eps, every pair once) and the pressure (virial only: the
/// grains are at rest) of granvox's report. The paths in the script are relative to its own
/// directory, so LAMMPS runs it from there (cd DIR && lmp -in X.in). At most max_lammps_sizes
/// grain sizes (a table per pair of them): more is refused with output_error.
template <int D>
void write_lammps_input(const std::string& input, const std::string& table, const std::string& data,
                        const packing_record<D, double>& p, int points = 10000) {
    const detail::lammps_view<D> v(p, input, "a LAMMPS input");
    const grain_sizes& sizes = v.sizes;
    const detail::lammps_box& box = v.box;
    check_lammps_sizes(sizes, input);
    const auto rel = [&](const std::string& target) {
        namespace fs = std::filesystem;
        const fs::path dir = fs::absolute(fs::path(input)).parent_path();
        const fs::path r = fs::absolute(fs::path(target)).lexically_relative(dir);
        return r.empty() ? fs::absolute(fs::path(target)).string() : r.string();
    };
    {
        text_output file(table);
        auto& out = *file;
        out << "# granvox " << version_string << ": the " << p.potential
            << " contact law U(r) = eps U(1 - r/sigma), eps = 1, for each pair of grain sizes\n";
        with_named_potential(p.potential, [&]<class P>() {
            const P law{};
            for (std::size_t i = 0; i < sizes.radii.size(); ++i)
                for (std::size_t j = i; j < sizes.radii.size(); ++j) {
                    const double sigma = sizes.radii[i] + sizes.radii[j], rlo = sigma / 4;
                    // dF/dr = -U''(delta) / sigma^2 at both ends
                    const double fp_lo = -law.d2(1 - rlo / sigma) / (sigma * sigma);
                    const double fp_hi = -law.d2(0.0) / (sigma * sigma);
                    out << "\nGV_" << i + 1 << '_' << j + 1 << "\nN " << points << " RSQ " << rlo
                        << ' ' << sigma << " FPRIME " << fp_lo << ' ' << fp_hi << "\n\n";
                    const double s0 = rlo * rlo, ds = (sigma * sigma - s0) / (points - 1);
                    for (int k = 0; k < points; ++k) {
                        const double r = k + 1 == points ? sigma : std::sqrt(s0 + k * ds);
                        const double delta = std::max(0.0, 1 - r / sigma);
                        out << k + 1 << ' ' << r << ' ' << law.value(delta) << ' '
                            << law.d1(delta) / sigma << '\n';
                    }
                }
            return 0;
        });
        file.close();
    }
    text_output file(input);
    auto& out = *file;
    double dmin = 2 * sizes.radii.front();
    out << "# granvox " << version_string << ": the packing of " << rel(data) << " with granvox's "
        << p.potential << " contact law, one pair table per pair of grain sizes\n"
        << "# (atom types 1 to " << sizes.radii.size() << ": radii";
    for (const double r : sizes.radii)
        out << ' ' << r;
    out << ").\n# Run from this directory: lmp -in " << rel(input)
        << " prints granvox's energy and pressure; include it to go on (minimize, ...).\n"
        << "units lj\ndimension " << D << "\nboundary p p p\natom_style sphere\n";
    const Eigen::Matrix3d& c = box.cell;
    if (std::abs(c(0, 1)) > c(0, 0) / 2 || std::abs(c(0, 2)) > c(0, 0) / 2 ||
        std::abs(c(1, 2)) > c(1, 1) / 2)
        out << "box tilt large\n";
    out << "read_data " << rel(data) << "\npair_style table spline " << points << '\n';
    for (std::size_t i = 0; i < sizes.radii.size(); ++i)
        for (std::size_t j = i; j < sizes.radii.size(); ++j)
            out << "pair_coeff " << i + 1 << ' ' << j + 1 << ' ' << rel(table) << " GV_" << i + 1
                << '_' << j + 1 << '\n';
    out << "neighbor " << dmin / 10 << " bin\nneigh_modify delay 0 every 1 check yes\n"
        << "compute granvox_virial all pressure NULL virial\n"
        << "thermo_style custom step pe c_granvox_virial\n"
        << "thermo_modify norm no format float %.17g\n"
        << "run 0\n"
        << "print \"granvox energy $(pe:%.17g) pressure $(c_granvox_virial:%.17g)\"\n";
    file.close();
}

} // namespace granvox::io
