/// @file cmd_crystals.cpp  `granvox crystals`: counts per crystal system and mean +- standard
/// deviation of A_G, A_C and A^U over the de Jong et al. 2015 DFT tensors (paper Fig. 2a).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "command.hpp"
#include "granvox/io/crystal_db.hpp"
#include "granvox/tensor/report.hpp"

namespace granvox::cli {

namespace {

/// Mean and population standard deviation (numpy's default) of the finite values.
struct moments {
    double mean = 0, stdev = 0;
    long count = 0;
};

moments moments_of(const std::vector<double>& x) {
    moments m;
    for (const double v : x)
        if (std::isfinite(v)) {
            m.mean += v;
            ++m.count;
        }
    if (m.count == 0)
        return {std::nan(""), std::nan(""), 0};
    m.mean /= double(m.count);
    for (const double v : x)
        if (std::isfinite(v))
            m.stdev += (v - m.mean) * (v - m.mean);
    m.stdev = std::sqrt(m.stdev / double(m.count));
    return m;
}

nlohmann::json to_json(const moments& m) {
    return {
        {"mean", io::json_number(m.mean)}, {"std", io::json_number(m.stdev)}, {"count", m.count}};
}

} // namespace

int run_crystals(std::span<char*> args) {
    return guarded("crystals", [&] {
        po::options_description opts("options");
        std::string conv_name, file;
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout")(
            "convention", po::value(&conv_name)->default_value("paper"),
            "shear-probe normalisation: engineering | paper")(
            "file", po::value(&file)->required()->value_name("FILE"),
            "database: gzip or plain pandas-split JSON (elastic_tensor_2015.json.gz)");
        po::positional_options_description pos;
        pos.add("file", 1);
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm, "crystals"))
            return exit_ok;
        const convention conv = convention_names.parse_option("convention", conv_name);
        const auto records = io::read_crystal_db(file);

        std::map<io::crystal_system, long> counts;
        for (const auto s : io::all_crystal_systems)
            counts[s] = 0;
        std::vector<double> ag, ac, au;
        ensemble_anisotropy<double> ens;
        double max_au_diff = 0; // against the database's own A^U column
        for (const auto& rec : records) {
            ++counts[io::crystal_system_of(rec.space_group)];
            const tensor_report<double> r = analyse<3, double>(rec.elastic_tensor, conv);
            ag.push_back(r.a.A_G);
            ac.push_back(r.a.A_C);
            au.push_back(r.vr.A_U);
            ens.add(r.a);
            max_au_diff = std::max(max_au_diff, std::abs(r.vr.A_U - rec.elastic_anisotropy));
        }
        const moments mg = moments_of(ag), mc = moments_of(ac), mu = moments_of(au);
        if (vm.count("json")) {
            nlohmann::json cj;
            for (const auto& [s, n] : counts)
                cj[std::string(io::to_string(s))] = n;
            print_json({{"command", "crystals"},
                        {"file", file},
                        {"convention", to_string(conv)},
                        {"tensors", records.size()},
                        {"counts", cj},
                        {"A_G", to_json(mg)},
                        {"A_C", to_json(mc)},
                        {"A_U", to_json(mu)},
                        {"ensemble_A_G", io::json_number(ens.A_G())},
                        {"ensemble_A_C", io::json_number(ens.A_C())},
                        {"max_abs_diff_A_U_vs_database", io::json_number(max_au_diff)}});
            return exit_ok;
        }
        std::printf("%zu tensors from %s (convention %s)\n", records.size(), file.c_str(),
                    std::string(to_string(conv)).c_str());
        for (auto it = counts.rbegin(); it != counts.rend(); ++it)
            std::printf("  %-13s %5ld\n", std::string(io::to_string(it->first)).c_str(),
                        it->second);
        std::printf("A_G = %.4f +- %.4f\nA_C = %.4f +- %.4f\nA_U = %.4f +- %.4f\n", mg.mean,
                    mg.stdev, mc.mean, mc.stdev, mu.mean, mu.stdev);
        std::printf("ensemble <G_AC>/<G_DC> = %.4f, <U_AC>/<sqrt(B_DC G_DC)> = %.4f\n", ens.A_G(),
                    ens.A_C());
        std::printf("max |A_U - database elastic_anisotropy| = %.3g\n", max_au_diff);
        return exit_ok;
    });
}

} // namespace granvox::cli
