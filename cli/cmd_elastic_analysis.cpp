/// @file cmd_elastic_analysis.cpp  `granvox elastic-analysis`: directional moduli, wave speeds and
/// closest symmetric tensors of Voigt matrices read one per line, or the symmetry classes found
/// for the crystal database (workflow/elastic_analysis.hpp).
#include <cstdint>
#include <cstdio>
#include <string>

#include "command.hpp"
#include "granvox/io/crystal_db.hpp"
#include "granvox/io/fields.hpp"
#include "granvox/io/matrix_lines.hpp"
#include "granvox/workflow/elastic_analysis.hpp"

namespace granvox::cli {

namespace {

/// The number of a field of a table (NaN if absent).
double number_of(const std::vector<field>& t, const char* name) {
    const field_value* v = find_field(t, name);
    return v && std::holds_alternative<double>(*v) ? std::get<double>(*v) : std::nan("");
}

Eigen::VectorXd vector_of(const std::vector<field>& t, const char* name) {
    return std::get<Eigen::VectorXd>(*find_field(t, name));
}

std::string direction_text(const Eigen::VectorXd& n) {
    std::string s = "[";
    char b[32];
    for (Eigen::Index k = 0; k < n.size(); ++k) {
        std::snprintf(b, sizeof b, "%s%.4f", k ? " " : "", n[k]);
        s += b;
    }
    return s + "]";
}

/// The human summary of one tensor's fields: one line per quantity.
void print_summary(int dim, std::size_t line, const std::vector<field>& t) {
    const bool pd = std::get<bool>(*find_field(t, "positive_definite"));
    std::printf("line %zu: %dD, %s, symmetry class %s (tolerance %g)\n", line, dim,
                pd ? "positive definite" : "NOT positive definite",
                std::get<std::string>(*find_field(t, "symmetry_class")).c_str(),
                number_of(t, "symmetry_tolerance"));
    for (const char* q : {"E", "beta", "G", "nu"}) {
        const std::string s(q);
        std::printf("  %-5s min %12.6g at %-26s max %12.6g at %s\n", q,
                    number_of(t, (s + "_min").c_str()),
                    direction_text(vector_of(t, (s + "_min_n").c_str())).c_str(),
                    number_of(t, (s + "_max").c_str()),
                    direction_text(vector_of(t, (s + "_max_n").c_str())).c_str());
    }
    std::printf("  Hill  K %.6g  G %.6g  E %.6g  nu %.6g\n", number_of(t, "K_Hill"),
                number_of(t, "G_Hill"), number_of(t, "E_Hill"), number_of(t, "nu_Hill"));
    for (int k = 0; k < dim; ++k) {
        const std::string x = dim == 3 ? wave_mode_name<3>(k) : wave_mode_name<2>(k);
        std::printf("  v_%-3s min %12.6g at %-26s max %12.6g at %s  (density %g)\n", x.c_str(),
                    number_of(t, ("v_" + x + "_min").c_str()),
                    direction_text(vector_of(t, ("v_" + x + "_min_n").c_str())).c_str(),
                    number_of(t, ("v_" + x + "_max").c_str()),
                    direction_text(vector_of(t, ("v_" + x + "_max_n").c_str())).c_str(),
                    number_of(t, "density"));
    }
    std::printf("  distance to");
    for (const field& f : t)
        if (f.name.rfind("distance_", 0) == 0)
            std::printf(" %s %.3g", f.name.substr(9).c_str(), std::get<double>(f.value));
    std::printf("\n");
}

/// The human summary of the crystal symmetry table: the counts, the confusion matrix as a table
/// of integers (declared systems by row, classes found by column) and the misses.
void print_crystal_summary(const std::vector<field>& t) {
    auto count = [&](const char* name) {
        return static_cast<long long>(std::get<std::int64_t>(*find_field(t, name)));
    };
    auto texts = [&](const char* name) {
        return std::get<std::vector<std::string>>(*find_field(t, name));
    };
    std::printf("%lld tensors at symmetry tolerance %g: %lld recovered, %lld more symmetric, %lld "
                "less symmetric, %lld other (%.3f ms a tensor)\n",
                count("tensors"), number_of(t, "symmetry_tolerance"), count("recovered"),
                count("more_symmetric"), count("less_symmetric"), count("other"),
                1e3 * number_of(t, "seconds_per_tensor"));
    const auto declared = texts("declared"), found = texts("found");
    const auto& confusion = std::get<Eigen::MatrixXd>(*find_field(t, "confusion"));
    std::printf("%-14s", "declared\\found");
    for (const auto& f : found)
        std::printf(" %12s", f.c_str());
    std::printf("\n");
    for (std::size_t r = 0; r < declared.size(); ++r) {
        std::printf("%-14s", declared[r].c_str());
        for (Eigen::Index c = 0; c < confusion.cols(); ++c)
            std::printf(" %12lld", static_cast<long long>(confusion(Eigen::Index(r), c)));
        std::printf("\n");
    }
    const auto misses = texts("misses");
    std::printf("less symmetric than declared (%zu):", misses.size());
    for (const auto& m : misses)
        std::printf(" %s", m.c_str());
    std::printf("\n");
}

} // namespace

int run_elastic_analysis(std::span<char*> args) {
    return guarded("elastic-analysis", [&] {
        po::options_description opts("options");
        std::string file;
        elastic_analysis_options o;
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "density", po::value(&o.density)->default_value(o.density),
            "mass density of the material (wave speeds); a packing of grains of density "
            "rho_g at packing fraction phi has rho_g phi")(
            "symmetry-tolerance",
            po::value(&o.symmetry_tolerance)->default_value(o.symmetry_tolerance),
            "relative distance |C - C_class|/|C| up to which C counts as of a class")(
            "crystals", "FILE is the crystal database: report the symmetry classes found "
                        "against the declared crystal systems")(
            "file", po::value(&file)->required()->value_name("FILE|-"),
            "input file, or - for stdin");
        po::positional_options_description pos;
        pos.add("file", 1);
        po::variables_map vm;
        if (!parse_options(
                args, opts, pos, vm, "elastic-analysis",
                "Each input line holds one symmetric Voigt matrix, row-major: 9 numbers (2D:\n"
                "xx yy xy) or 36 numbers (3D: xx yy zz yz xz xy), engineering shear strains.\n"
                "Lines starting with # are comments. Reports the\n"
                "extremes over directions of Young's modulus E, the linear compressibility\n"
                "beta, the shear modulus G and Poisson's ratio nu, the Hill estimates, the\n"
                "extreme wave speeds and the distance to each symmetry class\n"
                "(docs/ANISOTROPY.md)."))
            return exit_ok;
        o.check();
        const bool json = vm.count("json") > 0;
        if (vm.count("crystals")) {
            const auto table = workflow::crystal_symmetry_fields(io::read_crystal_db(file), o);
            if (json) {
                nlohmann::json j = io::to_json(table);
                j["command"] = "elastic-analysis";
                j["file"] = file;
                print_json(j);
            } else {
                print_crystal_summary(table);
            }
            return exit_ok;
        }
        io::input_file input(file);
        const auto in = io::read_voigt_matrices(input.stream(), input.name(), 0);
        // Every tensor first, so that a bad line prints nothing, in text as in JSON.
        std::vector<std::vector<field>> tables;
        for (std::size_t k = 0; k < in.matrices.size(); ++k) {
            try {
                tables.push_back(workflow::elastic_analysis_fields(in.matrices[k], o));
            } catch (const parameter_error&) {
                throw;
            } catch (const std::invalid_argument& e) {
                throw std::invalid_argument(std::string(input.name()) + " line " +
                                            std::to_string(in.line_numbers[k]) + ": " + e.what());
            }
        }
        nlohmann::json out = nlohmann::json::array();
        for (std::size_t k = 0; k < tables.size(); ++k) {
            if (json) {
                nlohmann::json j = io::to_json(tables[k]);
                j["line"] = in.line_numbers[k];
                out.push_back(j);
            } else {
                print_summary(in.dim, in.line_numbers[k], tables[k]);
            }
        }
        if (json)
            print_json({{"command", "elastic-analysis"},
                        {"dimension", in.dim},
                        {"density", o.density},
                        {"symmetry_tolerance", o.symmetry_tolerance},
                        {"tensors", out}});
        return exit_ok;
    });
}

} // namespace granvox::cli
