/// @file cmd_convert.cpp  `granvox convert`: a packing from one file format to another (HDF5,
/// LAMMPS data and dump, GSD, extended XYZ), the options, then the library's workflow
/// (workflow/convert.hpp) and its report as text or JSON.
#include <string>

#include "command.hpp"
#include "granvox/workflow/convert.hpp"

namespace granvox::cli {

int run_convert(std::span<char*> args) {
    return guarded("convert", [&] {
        workflow::convert_options o;
        std::string formats;
        for (const auto& t : io::packing_format_table)
            formats += std::string(formats.empty() ? "" : " | ") +
                       std::string(io::packing_format_names.name(t.format));
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "in", po::value(&o.in)->required()->value_name("FILE"), "the file to convert")(
            "out", po::value(&o.out)->required()->value_name("FILE"),
            "the file to write (a LAMMPS data file X.data gets the input script X.in and the "
            "pair table X.table beside it)")(
            "in-format", po::value(&o.in_format),
            ("format of --in (default: by extension): " + formats).c_str())(
            "out-format", po::value(&o.out_format),
            ("format of --out (default: by extension): " + formats).c_str())(
            "path", po::value(&o.source.group),
            "HDF5 input: the group of the packing (default: the file's packing, e.g. sweep/03)")(
            "frame", po::value(&o.source.frame)->default_value(-1),
            "dump, GSD or extended XYZ input: the frame, 0-based (-1: the last)")(
            "dim", po::value(&o.source.dim)->default_value(0),
            "the dimension expected, 2 or 3 (0: the file's)")(
            "potential", po::value(&o.source.potential),
            ("contact law of the packing read: " + potential_choices() +
             " where the file names none (default harmonic; one that contradicts the file's is "
             "refused)")
                .c_str())("table-points", po::value(&o.table_points)->default_value(o.table_points),
                          "LAMMPS output: rows of each pair table")(
            "force", "overwrite existing output files");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "convert"))
            return exit_ok;
        o.force = vm.count("force") > 0;
        const auto report = workflow::convert(o);
        if (vm.count("json"))
            print_json(io::to_json(report));
        else
            print_fields(report);
        return exit_ok;
    });
}

} // namespace granvox::cli
