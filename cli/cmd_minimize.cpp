/// @file cmd_minimize.cpp  `granvox minimize`: relax a given configuration in a square/cubic
/// periodic box (the side-by-side input of the LAMMPS benchmark).
#include <cmath>
#include <cstdio>
#include <string>

#include "granvox/io/matrix_lines.hpp"
#include "packing_common.hpp"

namespace granvox::cli {

namespace {

template <int D>
int minimize_config(const std::vector<io::number_line>& lines, const std::string& name, double L,
                    const minimizer_options& m, bool json) {
    const int n = int(lines.size());
    Eigen::VectorXd x(D * n), r(n);
    for (int k = 0; k < n; ++k) {
        const auto& v = lines[std::size_t(k)].values;
        // The periodic image in [-L/2, L/2): the same configuration, but with |x| <= L/2 the
        // spacing of doubles near the largest coordinate is half that near L, so forces resolve
        // to 1e-14 also in large boxes (2D N = 4096 has L = 74, where the spacing near 74 is
        // 1.4e-14). For a start in [0, L) the shift x - L is exact (Sterbenz).
        for (int a = 0; a < D; ++a) {
            const double c = v[std::size_t(a)];
            x[D * k + a] = c - L * std::floor(c / L + 0.5);
        }
        r[k] = v[D];
        if (!(r[k] > 0))
            throw io::input_error(name, lines[std::size_t(k)].line, "radius must be positive");
        if (2 * r[k] >= L)
            throw io::input_error(name, lines[std::size_t(k)].line,
                                  "grain diameter " + std::to_string(2 * r[k]) +
                                      " does not fit in the box of side " + std::to_string(L));
    }
    periodic_scene<D, harmonic, double> s(periodic<D, double>::cube(L), r);
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = minimize::run(s, x, m.choice);
    const double secs = seconds_since(t0);
    const packing_report rep = report_of(s, x, double(res.max_force), res.iterations, secs);
    if (json) {
        nlohmann::json j = to_json(rep);
        j["command"] = "minimize";
        j["dimension"] = D;
        j["minimizer"] = m.name;
        j["status"] = std::string(minimize::to_string(res.stat));
        j["evaluations"] = res.evaluations;
        j["tolerance"] = m.choice.force_tol;
        j["diagnosis"] = res.diagnosis;
        print_json(j);
    } else {
        print_report(rep);
        std::printf("status %s, %ld evaluations%s%s\n",
                    std::string(minimize::to_string(res.stat)).c_str(), res.evaluations,
                    res.diagnosis.empty() ? "" : ": ", res.diagnosis.c_str());
    }
    return res.converged() ? exit_ok : exit_failure;
}

} // namespace

int run_minimize(std::span<char*> args) {
    return guarded("minimize", [&] {
        po::options_description opts("options");
        std::string init;
        double L = 0;
        int dim = 0;
        minimizer_options m;
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "init", po::value(&init)->required(),
            "configuration: one grain a line, x y [z] radius; # comments (positions are "
            "minimised as their periodic images in [-L/2, L/2))")(
            "box", po::value(&L)->required(), "side L of the square/cubic periodic box")(
            "dim", po::value(&dim)->default_value(0), "dimension (default: from the columns)");
        add_minimizer_options(opts, m, "", true);
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm,
                           "granvox minimize --init FILE.txt --box L [--dim D] [--tol F] "
                           "[--minimizer NAME] [--json]"))
            return exit_ok;
        if (!(L > 0) || !std::isfinite(L))
            throw usage_error("--box must be a positive side length");
        finish_minimizer_options(m);
        if (dim != 0 && dim != 2 && dim != 3)
            throw usage_error("--dim must be 2 or 3");
        io::input_file in(init);
        const auto lines = io::read_number_lines(in.stream(), in.name());
        if (lines.size() < 2)
            throw io::input_error(in.name(),
                                  "need at least 2 grains, found " + std::to_string(lines.size()));
        const std::size_t cols = lines.front().values.size();
        if (dim == 0)
            dim = cols == 3 ? 2 : cols == 4 ? 3 : 0;
        for (const auto& l : lines)
            if (l.values.size() != std::size_t(dim + 1) || dim == 0)
                throw io::input_error(
                    in.name(), l.line,
                    "expected " +
                        (dim ? std::to_string(dim + 1) : std::string("3 (x y r) or 4 (x y z r)")) +
                        " numbers, found " + std::to_string(l.values.size()));
        const bool json = vm.count("json") > 0;
        return dim == 2 ? minimize_config<2>(lines, in.name(), L, m, json)
                        : minimize_config<3>(lines, in.name(), L, m, json);
    });
}

} // namespace granvox::cli
