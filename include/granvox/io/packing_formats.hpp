/// @file packing_formats.hpp  The files a packing can be written to and read from: granvox's HDF5
/// record and the formats of LAMMPS, HOOMD-blue (GSD) and OVITO/ASE (extended XYZ), in one
/// table that names each, its file extensions and what it carries; one reader and one writer
/// over all of them (workflow/convert.hpp and the Python module call them).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <variant>

#include "granvox/core/enum_names.hpp"
#include "granvox/core/parameter_error.hpp"
#include "granvox/io/extxyz.hpp"
#include "granvox/io/gsd.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/io/lammps.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/io/stored_model.hpp"

namespace granvox::io {

enum class packing_format { hdf5, extxyz, lammps_data, lammps_dump, gsd };

inline constexpr enum_names<packing_format, 5> packing_format_names{
    "packing format",
    {{{packing_format::hdf5, "hdf5"},
      {packing_format::extxyz, "extxyz"},
      {packing_format::lammps_data, "lammps-data"},
      {packing_format::lammps_dump, "lammps-dump"},
      {packing_format::gsd, "gsd"}}}};

/// What a format is: its file extensions (the first is the usual one) and what it keeps.
struct packing_format_traits {
    packing_format format;
    std::array<std::string_view, 2> extensions;
    std::string_view keeps; ///< what comes back, as docs/FORMAT.md says it
};

inline constexpr std::array<packing_format_traits, 5> packing_format_table{{
    {packing_format::hdf5, {".h5", ".hdf5"}, "everything, bit for bit (walls, meshes, results)"},
    {packing_format::extxyz,
     {".xyz", ".extxyz"},
     "periodic packings bit for bit; walls are shown (type V) but not read back"},
    {packing_format::lammps_data,
     {".data", ".lmp"},
     "periodic packings bit for bit (a cell not upper triangular is rotated)"},
    {packing_format::lammps_dump,
     {".dump", ".lammpstrj"},
     "periodic packings bit for bit (a tilted box's lengths to an ulp)"},
    {packing_format::gsd,
     {".gsd", ".gsd"},
     "periodic packings: float32 for HOOMD, bit for bit from granvox's logged state"},
}};

/// The format `given` names ("" for the one `path`'s extension says), or parameter_error
/// naming `option` ("in_format", "out_format").
inline packing_format packing_format_of(const std::string& path, const std::string& given,
                                        const std::string& option) {
    if (!given.empty())
        return packing_format_names.parse_option(option, given);
    const std::string ext = std::filesystem::path(path).extension().string();
    for (const auto& t : packing_format_table)
        for (const auto e : t.extensions)
            if (ext == e)
                return t.format;
    std::string known;
    for (const auto& t : packing_format_table)
        known += std::string(known.empty() ? "" : ", ") + std::string(t.extensions[0]) + " " +
                 std::string(packing_format_names.name(t.format));
    throw parameter_error("cannot tell the format of '" + path + "' from its extension (" + known +
                          "): give {" + option + "}");
}

/// A packing of either dimension.
using any_packing_record = std::variant<packing_record<2, double>, packing_record<3, double>>;

/// Where to find the packing in a file: the HDF5 group ("" for the file's packing), the frame of
/// a dump, GSD or extended XYZ file (-1 the last), the dimension expected (0 the file's), and the
/// potential of a file that names none ("": harmonic; one that contradicts the file's is refused:
/// imported_potential).
struct packing_source {
    std::string group;
    long frame = -1;
    int dim = 0;
    std::string potential;
};

namespace detail {

template <class Make>
any_packing_record record_of_dim(int dim, int expected, const std::string& path, Make&& make) {
    if (expected != 0 && dim != expected)
        throw input_error(path, "holds a " + std::to_string(dim) + "D packing, but {dim} " +
                                    std::to_string(expected) + " was asked for");
    if (dim == 2)
        return make.template operator()<2>();
    return make.template operator()<3>();
}

} // namespace detail

/// Reads the packing of file `path` in format `f` (input_error naming the file for anything it
/// cannot read; walls come back from HDF5 only).
inline any_packing_record read_packing_file(const std::string& path, packing_format f,
                                            const packing_source& src = {}) {
    check_expected_dimension(src.dim);
    if (src.frame < -1)
        throw parameter_error("{frame} must be -1 (the last) or a frame number >= 0, got " +
                              std::to_string(src.frame));
    if (!src.potential.empty() && !names_potential(src.potential))
        throw parameter_error("{potential} must be " + potential_choices() + ", got '" +
                              src.potential + "'");
    switch (f) {
    case packing_format::hdf5: {
        h5_file h(path, file_mode::read_only);
        const std::string group = stored_group(h, path, src.group);
        const int dim = stored_dimension(h, path, group, src.dim);
        const std::string model = stored_model_name(h, path, group);
        if (model != "packing")
            throw input_error(path, "group '" + group + "' holds a " + model + ", not a packing");
        any_packing_record rec = dim == 2 ? any_packing_record(read_packing<2, double>(h, group))
                                          : any_packing_record(read_packing<3, double>(h, group));
        std::visit(
            [&](auto& r) { r.potential = imported_potential(r.potential, src.potential, path); },
            rec);
        return rec;
    }
    case packing_format::extxyz: {
        const auto fr = read_extxyz_frame(path, src.frame);
        return detail::record_of_dim(fr.dim, src.dim, path, [&]<int D>() {
            return any_packing_record(record_of<D>(fr, path, src.potential));
        });
    }
    case packing_format::lammps_data:
    case packing_format::lammps_dump: {
        const bool data = f == packing_format::lammps_data;
        const auto fr =
            data ? read_lammps_data_frame(path) : read_lammps_dump_frame(path, src.frame);
        return detail::record_of_dim(fr.dimension(), src.dim, path, [&]<int D>() {
            return any_packing_record(detail::record_of_lammps<D>(
                fr, std::string(packing_format_names.name(f)), path, src.potential));
        });
    }
    case packing_format::gsd: {
        const auto fr = read_gsd_frame(path, src.frame);
        return detail::record_of_dim(fr.dim, src.dim, path, [&]<int D>() {
            return any_packing_record(record_of<D>(fr, path, src.potential));
        });
    }
    }
    throw std::logic_error("read_packing_file: unknown format");
}

} // namespace granvox::io
