/// @file packing_scene.hpp  A stored packing as a scene, for the commands that read one (moduli,
/// rearrangements): the packing group of a file, its dimension, its record, and the scene and
/// state the record describes (periodic harmonic or Hertzian, fixed or flexible walls with their
/// free vertices), every check with a message naming the file and the group.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "boundary_common.hpp"
#include "command.hpp"
#include "granvox/io/packing.hpp"

namespace granvox::cli {

/// The packing group to use: `path` if given, else "packing"; a sweep file needs a path.
inline std::string packing_group(const io::h5_file& f, const std::string& file,
                                 const std::string& path) {
    if (!path.empty()) {
        if (!f.is_group(path))
            throw io::input_error(file, "no packing group '" + path + "'");
        return path;
    }
    if (f.is_group("packing"))
        return "packing";
    if (f.is_group("sweep")) {
        const auto names = f.open_group("sweep").member_names();
        throw io::input_error(file, "no group 'packing' but a sweep of " +
                                        std::to_string(names.size()) +
                                        " packings: choose one with --path sweep/" +
                                        (names.empty() ? std::string("00") : names.front()));
    }
    throw io::input_error(file, "no packing in this file (no group 'packing'; written by "
                                "granvox jam or granvox sweep?)");
}

/// The dimension of the packing at `path`, 2 or 3, and `expected` unless 0.
inline int packing_dimension(const io::h5_file& f, const std::string& file, const std::string& path,
                             int expected) {
    std::int64_t dim = 0;
    {
        const io::h5_group g = f.open_group(path);
        if (!g.is_dataset("positions"))
            throw io::input_error(file,
                                  "group '" + path + "' is not a packing (no dataset 'positions')");
        dim = g.attribute_int64("dimension");
    }
    if (dim != 2 && dim != 3)
        throw io::input_error(file, "packing '" + path + "' has dimension " + std::to_string(dim) +
                                        " (expected 2 or 3)");
    if (expected != 0 && dim != expected)
        throw io::input_error(file, "packing '" + path + "' has dimension " + std::to_string(dim) +
                                        ", but --dim " + std::to_string(expected) +
                                        " was asked for");
    return int(dim);
}

/// Reads the packing at `path` of dimension D and closes the file.
template <int D>
io::packing_record<D, double> read_and_close(io::h5_file& f, const std::string& path) {
    auto rec = io::read_packing<D, double>(f, path);
    f.close();
    return rec;
}

/// Calls f(scene, x) with the scene and state of record `rec` (group `path` of `file`) and
/// returns what f returns.
template <int D, class F>
auto with_packing_scene(const std::string& file, const io::packing_record<D, double>& rec,
                        const std::string& path, F&& f) {
    const std::string where = "packing '" + path + "'";
    if (!rec.positions.allFinite() || !rec.radius.allFinite())
        throw io::input_error(file, where + ": non-finite grain position or radius");
    if (rec.potential != "harmonic" && rec.potential != "hertzian")
        throw io::input_error(file, where + ": unknown potential '" + rec.potential +
                                        "' (expected harmonic or hertzian)");
    Eigen::VectorXd x = io::grain_state(rec);
    if (rec.boundary == "pbc") {
        if (!(rec.cell.determinant() > 0))
            throw io::input_error(file, where + ": cell with det <= 0");
        const periodic<D, double> box(rec.cell);
        if (rec.potential == "harmonic") {
            periodic_scene<D, harmonic, double> s(box, rec.radius);
            return f(s, x);
        }
        periodic_scene<D, hertzian, double> s(box, rec.radius);
        return f(s, x);
    }
    if (rec.boundary != "fix" && rec.boundary != "flex")
        throw io::input_error(file, where + ": unknown boundary '" + rec.boundary +
                                        "' (expected pbc, fix or flex)");
    if (rec.potential != "harmonic")
        throw io::input_error(file, where + ": walls are built for the harmonic potential only");
    const bool any_free = std::find_if(rec.free_vertices.begin(), rec.free_vertices.end(),
                                       [](auto v) { return v != 0; }) != rec.free_vertices.end();
    if (rec.boundary == "fix") {
        if (any_free)
            throw io::input_error(file, where + ": fixed walls with free vertices");
        fixed_scene<D> s(io::walls_of<fixed_walls<D>>(rec, file), rec.radius);
        return f(s, x);
    }
    flexible_scene<D> s(io::walls_of<flexible_walls<D>>(rec, file), rec.radius);
    if (any_free) {
        std::vector<bool> mask;
        for (const auto v : rec.free_vertices)
            mask.push_back(v != 0);
        x = s.set_free(x, mask);
    }
    return f(s, x);
}

/// The options naming a stored packing, as the commands that read one take them: --in FILE,
/// --path GROUP, --dim D (0: the file's). check_stored_packing_options checks --dim.
inline void add_stored_packing_options(po::options_description& opts, std::string& in,
                                       std::string& path, int& dim) {
    opts.add_options()("in", po::value(&in)->required(),
                       "packing file written by granvox jam or sweep")(
        "path", po::value(&path),
        "packing group (default 'packing'; a sweep entry is e.g. sweep/03)")(
        "dim", po::value(&dim)->default_value(0),
        "expected dimension, 2 or 3 (0: take the file's)");
}

inline void check_stored_packing_options(int dim) {
    if (dim != 0 && dim != 2 && dim != 3)
        throw usage_error("--dim must be 2 or 3, got " + std::to_string(dim));
}

/// Opens `file`, finds its packing group (packing_group of `path`), checks its dimension
/// (`expected`, 0 for either), reads it and closes the file (so that f may rewrite it), then
/// calls f(scene, x, record, group) with its scene and state (with_packing_scene).
template <class F>
auto with_stored_packing(const std::string& file, const std::string& path, int expected, F&& f) {
    io::h5_file h(file, io::file_mode::read_only);
    const std::string group = packing_group(h, file, path);
    auto run = [&]<int D>(const io::packing_record<D, double>& rec) {
        return with_packing_scene<D>(file, rec, group, [&](auto& s, const Eigen::VectorXd& x) {
            return f(s, x, rec, group);
        });
    };
    if (packing_dimension(h, file, group, expected) == 2)
        return run(read_and_close<2>(h, group));
    return run(read_and_close<3>(h, group));
}

} // namespace granvox::cli
