/// @file voxel_library.hpp  A library of voxel packings read from the files `granvox jam` and
/// `granvox sweep` write with walls (--boundary fix or flex): every packing checked (walled,
/// harmonic, one voxel whose walls are a parallelepiped), a FLEX voxel relaxed out of shape
/// re-seated in the parallelepiped nearest to its walls (packing/tessellate.hpp, reseat_voxel).
/// What `granvox tessellate`, `granvox design` and their Python functions build from.
#pragma once

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "granvox/io/error.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/model/registry.hpp"
#include "granvox/packing/tessellate.hpp"
#include "granvox/potential/names.hpp"

namespace granvox::workflow {

/// One library entry: where it came from, its record, and the voxel packing it gives (a FIX
/// voxel's own; a FLEX voxel relaxed out of shape re-seated in the parallelepiped nearest to its
/// walls, reseat_voxel, fit its vertices' largest distance from that parallelepiped).
template <int D>
struct library_entry {
    std::string file, path;
    io::packing_record<D, double> record;
    voxel_packing<D> packing;
    double fit = 0;
};

/// The packing groups of a file written by granvox jam ("packing") or sweep ("sweep/<k>").
inline std::vector<std::string> packing_paths(const io::h5_file& f, const std::string& file) {
    if (f.is_group("packing"))
        return {"packing"};
    if (f.is_group("sweep")) {
        std::vector<std::string> out;
        for (const auto& k : f.open_group("sweep").member_names())
            out.push_back("sweep/" + k);
        if (!out.empty())
            return out;
    }
    throw io::input_error(file, "no voxel packings (no group 'packing' or 'sweep': written by "
                                "granvox jam or sweep with {boundary} fix?)");
}

/// The wall form of a library record; input_error if it names none.
template <int D>
wall_form record_form(const std::string& file, const io::packing_record<D, double>& r) {
    try {
        return wall_form_names.parse(r.wall_form);
    } catch (const std::invalid_argument&) {
        throw io::input_error(file, "unknown wall_form '" + r.wall_form + "'");
    }
}

/// Every packing of the library files, checked: walled, harmonic, one voxel whose vertices are
/// the corners of its edge matrix (a FIX voxel, or a FLEX one whose walls kept that shape) or
/// lie within voxel_fit_tolerance of the smallest radius of a parallelepiped (a FLEX voxel
/// relaxed in its walls: it fills that parallelepiped).
template <int D>
std::vector<library_entry<D>> read_library(const std::vector<std::string>& files) {
    std::vector<library_entry<D>> out;
    for (const auto& file : files) {
        io::h5_file f(file, io::file_mode::read_only);
        for (const auto& path : packing_paths(f, file)) {
            library_entry<D> e{file, path, io::read_packing<D, double>(f, path), {}, 0};
            const auto& r = e.record;
            const std::string where = "packing '" + path + "'";
            if (!model::packing_boundary_names.find(r.boundary) ||
                !model::boundary_walled(r.boundary))
                throw io::input_error(file, where + " has boundary '" + r.boundary +
                                                "': a tessellation is built from voxel packings "
                                                "({boundary} fix or flex)");
            if (!model::boundary_takes(r.boundary, r.potential))
                throw io::input_error(
                    file, where + ": boundary " + r.boundary + " is built for the " +
                              model::boundary_potentials(r.boundary) + " potential only");
            if (r.lattice != 1)
                throw io::input_error(file, where + " is a tessellation, not a voxel");
            const auto mesh = voxel_mesh<D, double>(r.cell);
            if (r.vertices.cols() != mesh.vertices())
                throw io::input_error(file, where + " has " + std::to_string(r.vertices.cols()) +
                                                " wall vertices, a voxel " +
                                                std::to_string(mesh.vertices()));
            double off = 0; // the largest distance of a wall vertex from its corner
            for (int v = 0; v < mesh.vertices(); ++v)
                off = std::max(off, (r.vertices.col(v) - mesh.vertex[std::size_t(v)]).norm());
            if (off <= 1e-9 * r.cell.norm()) {
                // a FIX voxel, or a FLEX one whose walls kept their shape
                e.packing = {r.positions, r.radius, r.cell};
            } else {
                const double fit = fit_parallelepiped<D, double>(r.vertices).distance;
                const double tol = voxel_fit_tolerance * r.radius.minCoeff();
                if (!(fit <= tol))
                    throw io::input_error(
                        file,
                        where + ": its walls are not a parallelepiped (a vertex lies " +
                            std::to_string(off) + " from its corner and " + std::to_string(fit) +
                            " from the nearest parallelepiped, more than " + std::to_string(tol) +
                            ", a tenth of the smallest radius), so copies would not "
                            "share faces");
                auto seated = reseat_voxel<D, double>(r.positions, r.radius, r.vertices,
                                                      {.which = minimize::method::newton},
                                                      record_form(file, r));
                if (!seated.relaxation.converged())
                    throw io::input_error(file, where +
                                                    ": re-seated in the parallelepiped nearest to "
                                                    "its walls, it did not relax: " +
                                                    seated.relaxation.diagnosis);
                e.packing = std::move(seated.packing);
                e.fit = seated.fit.distance;
            }
            out.push_back(std::move(e));
        }
    }
    return out;
}

/// The library's packings as voxel_packing.
template <int D>
std::vector<voxel_packing<D>> packings_of(const std::vector<library_entry<D>>& entries) {
    std::vector<voxel_packing<D>> out;
    for (const auto& e : entries)
        out.push_back(e.packing);
    return out;
}

/// The largest distance of a wall vertex of the library packings `used` from the parallelepiped
/// each fills (0 for FIX voxels).
template <int D>
double largest_fit(const std::vector<library_entry<D>>& entries, const std::vector<int>& used) {
    double out = 0;
    for (const int k : used)
        out = std::max(out, entries[std::size_t(k)].fit);
    return out;
}

/// The wall form shared by the library packings `used`; input_error if they differ.
template <int D>
wall_form library_form(const std::vector<library_entry<D>>& entries, const std::vector<int>& used) {
    const auto& first = entries[std::size_t(used[0])];
    for (const int k : used) {
        const auto& e = entries[std::size_t(k)];
        if (e.record.wall_form != first.record.wall_form)
            throw io::input_error(e.file,
                                  "packing '" + e.path + "' has wall form '" + e.record.wall_form +
                                      "', packing " + std::to_string(used[0]) + " '" +
                                      first.record.wall_form +
                                      "': the voxels of a tessellation share one wall form");
    }
    return record_form(first.file, first.record);
}

/// Throws io::input_error naming the file of the first packing of `used` whose voxel is not a
/// multiple of the first used one's (voxel_scale): the voxels of a tessellation share one shape.
template <int D>
void library_shape(const std::vector<library_entry<D>>& entries, const std::vector<int>& used) {
    const auto& first = entries[std::size_t(used[0])];
    for (const int k : used) {
        const auto& e = entries[std::size_t(k)];
        try {
            voxel_scale(e.packing, first.packing.h);
        } catch (const std::invalid_argument&) {
            throw io::input_error(e.file, "packing '" + e.path + "' (library packing " +
                                              std::to_string(k) +
                                              ") has a voxel of another shape than library "
                                              "packing " +
                                              std::to_string(used[0]) + " of " + first.file +
                                              ": the voxels of a tessellation share one shape");
        }
    }
}

/// The dimension of the first packing of the first library file, checked: 2 or 3, and
/// `expected` unless that is 0.
inline int library_dimension(const std::string& file, int expected) {
    io::h5_file f(file, io::file_mode::read_only);
    const auto paths = packing_paths(f, file);
    const int dim = int(f.open_group(paths.front()).attribute_int64("dimension"));
    if (expected != 0 && expected != dim)
        throw io::input_error(file, "holds " + std::to_string(dim) + "D packings, {dim} asks for " +
                                        std::to_string(expected));
    if (dim != 2 && dim != 3)
        throw io::input_error(file, "has dimension " + std::to_string(dim) + " (expected 2 or 3)");
    return dim;
}

} // namespace granvox::workflow
