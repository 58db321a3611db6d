/// @file cmd_rearrangements.cpp  `granvox rearrangements`: how far a stored packing can be
/// compressed or sheared before its contact network changes (packing/rearrangements.hpp; the
/// paper's Fig. 3): the smallest pressure increment dp_b or simple shear dgamma_b, and the
/// contacts made and broken there.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "granvox/core/clock.hpp"
#include "granvox/packing/rearrangements.hpp"
#include "packing_common.hpp"
#include "packing_scene.hpp"

namespace granvox::cli {

namespace {

enum class rearrangement_test { compress, shear };

inline constexpr enum_names<rearrangement_test, 2> rearrangement_test_names{
    "test", {{{rearrangement_test::compress, "compress"}, {rearrangement_test::shear, "shear"}}}};

/// What the shear test holds besides the cell or wall shape (rearrangement_params::hold_pressure).
enum class shear_hold { volume, pressure };

inline constexpr enum_names<shear_hold, 2> shear_hold_names{
    "hold", {{{shear_hold::volume, "volume"}, {shear_hold::pressure, "pressure"}}}};

struct rearrangements_cli {
    std::string in, path, test = "compress", shear = "xy", hold = "volume";
    int dim = 0;
    bool json = false;
    rearrangement_params<double> prm;
    minimizer_options relax{.name = "newton", .choice = {}};
};

/// The contacts of a key list as "i-j" (with its image), "i-wall f".
template <int D>
std::vector<std::string> key_names(const std::vector<contact_key<D>>& keys) {
    std::vector<std::string> out;
    for (const auto& k : keys) {
        std::string s = std::to_string(k[0]) + "-";
        if (k[1] < 0) {
            s += "wall " + std::to_string(k[2]);
        } else {
            s += std::to_string(k[1]);
            bool shifted = false;
            for (int a = 0; a < D; ++a)
                shifted = shifted || k[std::size_t(3 + a)] != 0;
            if (shifted) {
                s += " image";
                for (int a = 0; a < D; ++a)
                    s += " " + std::to_string(k[std::size_t(3 + a)]);
            }
        }
        out.push_back(s);
    }
    return out;
}

template <int D>
void change_fields(field_writer& w, const contact_changes<D>& c) {
    w.count("contacts_broken", long(c.broken.size()));
    w.count("wall_contacts_broken", c.broken_walls);
    w.count("contacts_made", long(c.made.size()));
    w.count("wall_contacts_made", c.made_walls);
    w.texts("broken", key_names<D>(c.broken));
    w.texts("made", key_names<D>(c.made));
}

template <class Scene>
int rearrangements_run(const rearrangements_cli& o, Scene& s, const Eigen::VectorXd& x,
                       const std::string& path, const std::string& boundary) {
    constexpr int D = Scene::dim;
    const auto t0 = std::chrono::steady_clock::now();
    const auto test = parse_option(rearrangement_test_names, "--test", o.test);
    rearrangement_params<double> prm = o.prm;
    if (test == rearrangement_test::shear) {
        int m = -1;
        for (int k = D; k < voigt_size<D>; ++k)
            if (voigt_label<D>(k) == o.shear)
                m = k;
        if (m < 0)
            throw usage_error("--shear must be " + std::string(D == 3 ? "yz, xz or xy" : "xy") +
                              " in " + std::to_string(D) + "D, got '" + o.shear + "'");
        prm.shear = m;
        prm.hold_pressure =
            parse_option(shear_hold_names, "--hold", o.hold) == shear_hold::pressure;
    }
    Eigen::VectorXd g(x.size());
    Scene s0 = s;
    s0.energy_gradient(x, g);
    const double max_force = g.size() > 0 ? g.lpNorm<Eigen::Infinity>() : 0.0;
    if (!(max_force <= 1e3 * prm.relax.force_tol))
        throw io::input_error(o.in, "packing '" + path + "' is not at force balance (max force " +
                                        std::to_string(max_force) +
                                        "): contact changes are measured from a relaxed state");
    std::vector<field> table;
    bool ok = true;
    std::string diagnosis;
    {
        field_writer w(table);
        w.text("test", o.test);
        w.text("boundary", boundary);
        w.count("dimension", D);
        w.count("grains", long(s.size()));
        w.number("pressure", s0.pressure(x));
        w.number("max_force", max_force);
        w.number("threshold", prm.threshold);
        if (test == rearrangement_test::compress) {
            const auto r = compression_test(s, x, prm);
            ok = r.ok;
            diagnosis = r.diagnosis;
            w.flag("changed", r.changed);
            w.number("dp_b", r.changed ? r.dp_b : std::nan(""));
            w.number("dp_last_unchanged", r.dp_last_unchanged);
            w.count("increment", r.increment);
            w.count("increments", prm.increments);
            w.number("dp_min", prm.dp_min);
            w.number("dp_max", prm.dp_max);
            w.number("pressure_reached", r.changed ? r.pressure_reached : std::nan(""));
            change_fields<D>(w, r.changes);
            w.count("relaxations", r.relaxations);
        } else {
            const auto r = shear_test(s, x, prm);
            ok = r.ok;
            diagnosis = r.diagnosis;
            w.text("shear", o.shear);
            w.text("hold", o.hold);
            w.flag("changed", r.changed);
            w.number("dgamma_b", r.changed ? r.gamma_b : std::nan(""));
            w.number("dgamma_lower", r.lower);
            w.number("precision", prm.precision);
            w.number("gamma_max", prm.gamma_max);
            w.number("pressure_at_dgamma_b", r.changed ? r.pressure_b : std::nan(""));
            change_fields<D>(w, r.changes);
            w.count("relaxations", r.relaxations);
            w.count("relax_iterations", r.iterations);
        }
        w.flag("ok", ok);
        w.text("diagnosis", diagnosis);
        w.number("seconds", seconds_since(t0));
    }
    if (o.json) {
        nlohmann::json j = io::to_json(table);
        j["command"] = "rearrangements";
        j["in"] = o.in;
        j["path"] = path;
        print_json(j);
    } else {
        std::printf("# granvox rearrangements: %s, packing '%s' (%dD, %s), %s test\n", o.in.c_str(),
                    path.c_str(), D, boundary.c_str(), o.test.c_str());
        print_fields(table);
    }
    if (!ok) {
        std::fprintf(stderr, "granvox rearrangements: the %s test did not finish: %s\n",
                     o.test.c_str(), diagnosis.c_str());
        return exit_failure;
    }
    return exit_ok;
}

} // namespace

int run_rearrangements(std::span<char*> args) {
    return guarded("rearrangements", [&] {
        rearrangements_cli o;
        po::options_description opts("options");
        opts.add_options()("help,h", "this text")("json", "machine-readable output on stdout");
        add_stored_packing_options(opts, o.in, o.path, o.dim);
        opts.add_options()("test", po::value(&o.test)->default_value(o.test),
                           "compress (pressure increments) | shear (simple shear, bisected)")(
            "threshold", po::value(&o.prm.threshold)->default_value(o.prm.threshold),
            "overlap above which a pair counts as a contact")(
            "increments", po::value(&o.prm.increments)->default_value(o.prm.increments),
            "compress: log-spaced pressure increments from --dp-min to --dp-max")(
            "dp-min", po::value(&o.prm.dp_min)->default_value(o.prm.dp_min),
            "compress: smallest increment")(
            "dp-max", po::value(&o.prm.dp_max)->default_value(o.prm.dp_max),
            "compress: largest increment")("shear", po::value(&o.shear)->default_value(o.shear),
                                           "shear: the component, xy (2D, 3D) | xz | yz (3D)")(
            "gamma-start", po::value(&o.prm.gamma_start)->default_value(o.prm.gamma_start),
            "shear: first strain, doubled until the contacts change")(
            "gamma-max", po::value(&o.prm.gamma_max)->default_value(o.prm.gamma_max),
            "shear: largest strain tried")(
            "precision", po::value(&o.prm.precision)->default_value(o.prm.precision),
            "shear: relative width of the final bracket")(
            "hold", po::value(&o.hold)->default_value(o.hold),
            "shear: volume (simple shear, the paper's) | pressure (sheared quasi-statically at "
            "the packing's pressure)");
        add_minimizer_options(opts, o.relax, "relaxation of every state: ");
        po::positional_options_description pos;
        po::variables_map vm;
        if (!parse_options(args, opts, pos, vm,
                           "granvox rearrangements --in FILE.h5 [--path GROUP] "
                           "[--test compress|shear] [--threshold T] [--increments K "
                           "--dp-min A --dp-max B] [--shear xy|xz|yz --gamma-start G "
                           "--gamma-max G --precision P --hold volume|pressure] [--json]"))
            return exit_ok;
        o.json = vm.count("json") > 0;
        finish_minimizer_options(o.relax);
        o.prm.relax = o.relax.choice;
        parse_option(rearrangement_test_names, "--test", o.test);
        auto positive = [](const char* name, double v) {
            if (!(v > 0) || !std::isfinite(v))
                throw usage_error(std::string(name) + " must be positive and finite");
        };
        positive("--threshold", o.prm.threshold);
        positive("--dp-min", o.prm.dp_min);
        positive("--dp-max", o.prm.dp_max);
        positive("--gamma-start", o.prm.gamma_start);
        positive("--gamma-max", o.prm.gamma_max);
        if (o.prm.increments < 1)
            throw usage_error("--increments must be >= 1");
        if (o.prm.dp_max < o.prm.dp_min)
            throw usage_error("--dp-max must be >= --dp-min");
        if (o.prm.gamma_max < o.prm.gamma_start)
            throw usage_error("--gamma-max must be >= --gamma-start");
        if (!(o.prm.precision > 0 && o.prm.precision < 1))
            throw usage_error("--precision must lie in (0, 1)");
        parse_option(shear_hold_names, "--hold", o.hold);
        if (vm.count("hold") && !vm["hold"].defaulted() &&
            parse_option(rearrangement_test_names, "--test", o.test) != rearrangement_test::shear)
            throw usage_error("--hold applies to --test shear only");
        check_stored_packing_options(o.dim);

        return with_stored_packing(
            o.in, o.path, o.dim,
            [&](auto& s, const Eigen::VectorXd& x, const auto& rec, const std::string& path) {
                if constexpr (contact_changes_possible<std::decay_t<decltype(s)>>)
                    return rearrangements_run(o, s, x, path, rec.boundary);
                else
                    throw io::input_error(o.in, "'" + path + "' holds a " + io::model_name(rec) +
                                                    ", whose contacts never change: "
                                                    "rearrangements needs a packing");
                return exit_ok;
            });
    });
}

} // namespace granvox::cli
