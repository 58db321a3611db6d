/// @file cmd_anisotropy.cpp  `granvox anisotropy`: measures of Voigt matrices read one per line.
#include <cstdio>
#include <string>

#include "command.hpp"
#include "granvox/io/matrix_lines.hpp"
#include "granvox/tensor/report.hpp"

namespace granvox::cli {

int run_anisotropy(std::span<char*> args) {
    return guarded("anisotropy", [&] {
        po::options_description opts("options");
        std::string conv_name, file;
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "convention", po::value(&conv_name)->default_value("paper"),
            "shear-probe normalisation: engineering | paper")(
            "file", po::value(&file)->required()->value_name("FILE|-"),
            "input file, or - for stdin");
        po::positional_options_description pos;
        pos.add("file", 1);
        po::variables_map vm;
        if (!parse_options(
                args, opts, pos, vm, "anisotropy",
                "Each input line holds one symmetric Voigt matrix, row-major: 9 numbers\n"
                "(2D: xx yy xy) or 36 numbers (3D: xx yy zz yz xz xy), engineering\n"
                "shear strains. Lines starting with # are comments."))
            return exit_ok;
        const convention conv = convention_names.parse_option("convention", conv_name);
        io::input_file input(file);
        const auto in = io::read_voigt_matrices(input.stream(), input.name(), 0);
        const bool json = vm.count("json") > 0;
        nlohmann::json out = nlohmann::json::array();
        if (!json)
            std::printf("# convention %s; A_U = %s\n# %5s %12s %12s %12s %12s %12s %12s %12s "
                        "%12s %12s\n",
                        std::string(to_string(conv)).c_str(), universal_index_definition(in.dim),
                        "line", "G_DC", "G_AC", "B_DC", "U_DC", "U_AC", "A_G", "A_C", "A_U",
                        "min_eig");
        for (std::size_t k = 0; k < in.matrices.size(); ++k) {
            const tensor_report<double> r = analyse(in.dim, in.matrices[k], conv);
            if (json) {
                std::vector<field> table;
                append_fields(table, r);
                nlohmann::json j = io::to_json(table);
                j["line"] = in.line_numbers[k];
                out.push_back(j);
            } else {
                std::printf("  %5zu %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g "
                            "%12.6g\n",
                            in.line_numbers[k], r.a.G_DC, r.a.G_AC, r.a.B_DC, r.a.U_DC, r.a.U_AC,
                            r.a.A_G, r.a.A_C, r.vr.A_U, r.min_eigenvalue);
            }
        }
        if (json)
            print_json({{"command", "anisotropy"},
                        {"dimension", in.dim},
                        {"convention", to_string(conv)},
                        {"A_U_definition", universal_index_definition(in.dim)},
                        {"tensors", out}});
        return exit_ok;
    });
}

} // namespace granvox::cli
