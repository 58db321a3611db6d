/// @file convert.hpp  `granvox convert` and `granvox.convert`: a packing from one file format to
/// another (io/packing_formats.hpp), every check before anything is written.
///
///   workflow::convert_options o;
///   o.in = "p.h5"; o.out = "p.data";       // LAMMPS data, with p.in and p.table beside it
///   const auto report = workflow::convert(o);
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "granvox/core/fields.hpp"
#include "granvox/core/parameter_error.hpp"
#include "granvox/io/atomic_write.hpp"
#include "granvox/io/packing_formats.hpp"
#include "granvox/potential/names.hpp"

namespace granvox::workflow {

struct convert_options {
    std::string in, in_format; ///< the file read and its format ("": by extension)
    /// HDF5 group, frame, dimension, and the potential of a file that names none
    io::packing_source source;
    std::string out, out_format; ///< the file written and its format ("": by extension)
    bool force = false;          ///< overwrite existing outputs
    int table_points = 10000;    ///< rows of each LAMMPS pair table
};

/// The files a conversion writes: `out`, and for a LAMMPS data file the input script and the
/// pair table beside it (out with the extensions .in and .table).
inline std::vector<std::string> convert_outputs(const std::string& out, io::packing_format to) {
    std::vector<std::string> files{out};
    if (to == io::packing_format::lammps_data) {
        std::filesystem::path p(out);
        files.push_back(p.replace_extension(".in").string());
        files.push_back(p.replace_extension(".table").string());
    }
    return files;
}

/// Converts the packing of `o.in` into `o.out` and returns what was done: the formats, the
/// packing (dimension, grains, boundary, potential), whether the cell was rotated into the
/// upright frame of LAMMPS and HOOMD, and the files written. Throws parameter_error for bad
/// options, input_error for what cannot be read, output_error for what cannot be written
/// (existing files without `force`, walls into a format without them, more grain sizes than a
/// LAMMPS input tabulates), all before writing anything.
inline std::vector<field> convert(const convert_options& o, io::writer who = io::writer::child) {
    if (o.in.empty())
        throw parameter_error("{path} is required (the file to convert)");
    if (o.out.empty())
        throw parameter_error("{out} is required (the file to write)");
    if (o.table_points < 16 || o.table_points > 10000000)
        throw parameter_error("{table_points} must be 16 to 10000000, got " +
                              std::to_string(o.table_points));
    const io::packing_format from = io::packing_format_of(o.in, o.in_format, "in_format");
    const io::packing_format to = io::packing_format_of(o.out, o.out_format, "out_format");
    const auto outputs = convert_outputs(o.out, to);
    namespace fs = std::filesystem;
    for (std::size_t k = 0; k < outputs.size(); ++k) {
        const auto& f = outputs[k];
        io::check_new_output(f, o.force);
        if (fs::weakly_canonical(f) == fs::weakly_canonical(o.in))
            throw io::output_error(f, "is the file read ({path}): write the conversion elsewhere");
        for (std::size_t j = 0; j < k; ++j)
            if (fs::weakly_canonical(f) == fs::weakly_canonical(outputs[j]))
                throw io::output_error(f, "would be both the data file and its LAMMPS input or "
                                          "table: give {out} the extension .data");
    }

    io::any_packing_record any = io::read_packing_file(o.in, from, o.source);
    return std::visit(
        [&](auto& rec) {
            constexpr int D = std::decay_t<decltype(rec.cell)>::RowsAtCompileTime;
            if (!names_potential(rec.potential)) // an HDF5 record of another version
                throw io::input_error(o.in, "names the potential '" + rec.potential +
                                                "', which granvox does not have");
            if (to != io::packing_format::hdf5 && to != io::packing_format::extxyz)
                io::require_periodic(rec, o.out, std::string(io::packing_format_names.name(to)));
            if (to == io::packing_format::lammps_data)
                io::check_lammps_sizes(io::grain_sizes(rec.radius), outputs[1]);
            switch (to) {
            case io::packing_format::hdf5:
                io::write_h5_atomically(
                    o.out, "convert", [&](io::h5_file& f) { io::write_packing(f, "packing", rec); },
                    who);
                break;
            case io::packing_format::extxyz:
                io::write_extxyz(o.out, rec);
                break;
            case io::packing_format::lammps_data:
                io::write_lammps_data(o.out, rec);
                io::write_lammps_input(outputs[1], outputs[2], o.out, rec, o.table_points);
                break;
            case io::packing_format::lammps_dump:
                io::write_lammps_dump(o.out, rec);
                break;
            case io::packing_format::gsd:
                io::write_gsd(o.out, rec);
                break;
            }
            std::vector<field> t;
            field_writer w(t);
            w.text("command", "convert");
            w.text("in", o.in);
            w.text("in_format", io::packing_format_names.name(from));
            w.text("out", o.out);
            w.text("out_format", io::packing_format_names.name(to));
            w.count("dimension", D);
            w.count("n_grains", long(rec.radius.size()));
            w.text("boundary", rec.boundary);
            w.text("potential", rec.potential);
            w.count("grain_sizes", long(io::grain_sizes(rec.radius).radii.size()));
            w.flag("rotated", rec.boundary == "pbc" && to != io::packing_format::hdf5 &&
                                  to != io::packing_format::extxyz &&
                                  io::upright_cell<D>(rec.cell).rotated);
            w.texts("written", outputs);
            w.text("keeps", io::packing_format_table[std::size_t(to)].keeps);
            return t;
        },
        any);
}

} // namespace granvox::workflow
