/// @file cmd_elastic_fit.cpp  `granvox elastic-fit`: the elastic tensor fitted to wave moduli (or
/// speeds), or to Young's and shear moduli, measured along a few directions
/// (workflow/elastic_fit.hpp).
#include <iterator>
#include <string>

#include "command.hpp"
#include "granvox/io/fields.hpp"
#include "granvox/io/matrix_lines.hpp"
#include "granvox/io/strict_json.hpp"
#include "granvox/workflow/elastic_fit.hpp"

namespace granvox::cli {

int run_elastic_fit(std::span<char*> args) {
    return guarded("elastic-fit", [&] {
        po::options_description opts("options");
        std::string file;
        inversion_options o;
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "starts", po::value(&o.starts)->default_value(o.starts),
            "wave fit: starts of the Levenberg-Marquardt search (the linear estimate, the "
            "isotropic tensor, then perturbations of the first)")(
            "perturbation", po::value(&o.perturbation)->default_value(o.perturbation),
            "wave fit: relative size of the perturbed starts")(
            "seed", seed_option(o.seed), "wave fit: seed of the perturbations")(
            "max-evaluations", po::value(&o.max_evaluations)->default_value(o.max_evaluations),
            "wave fit: residual evaluations per start")(
            "file", po::value(&file)->required()->value_name("FILE|-"),
            "JSON measurements, or - for stdin");
        po::positional_options_description pos;
        pos.add("file", 1);
        po::variables_map vm;
        if (!parse_options(
                args, opts, pos, vm, "elastic-fit",
                "Fits the elastic tensor C (Voigt, engineering shear) to measurements along a\n"
                "few directions, given as JSON:\n"
                "  {\"density\": 1, \"waves\": [{\"n\": [0, 0, 1], \"moduli\": [P, S1, S2]},\n"
                "                              {\"n\": [...], \"speeds\": [vP, vS1, vS2]}, ...]}\n"
                "(wave moduli rho v^2, fastest first; null: not measured) or\n"
                "  {\"young\": [{\"n\": [...], \"value\": E}, ...],\n"
                "   \"shear\": [{\"n\": [...], \"m\": [...], \"value\": G}, ...]}\n"
                "Waves: least squares on the Christoffel equation from several starts; Young's\n"
                "and shear moduli: one linear least-squares fit of the compliance. Reports C,\n"
                "whether the data determine it, other tensors that fit as well, and A_G, A_C\n"
                "of the fit (docs/ANISOTROPY.md, \"From measurements back to C\")."))
            return exit_ok;
        o.check();
        std::string text, name = file;
        {
            io::input_file input(file);
            text.assign(std::istreambuf_iterator<char>(input.stream()),
                        std::istreambuf_iterator<char>());
            name = input.name();
        }
        const workflow::fit_input in =
            workflow::read_fit_input(io::parse_strict_json(text, name), name);
        std::vector<field> table;
        try {
            table = workflow::elastic_fit_fields(in, o);
        } catch (const parameter_error&) {
            throw;
        } catch (const std::invalid_argument& e) { // a bad measurement: which file
            throw std::invalid_argument(name + ": " + e.what());
        }
        if (vm.count("json")) {
            nlohmann::json j = io::to_json(table);
            j["command"] = "elastic-fit";
            j["file"] = name;
            print_json(j);
        } else {
            print_fields(table);
        }
        return exit_ok;
    });
}

} // namespace granvox::cli
