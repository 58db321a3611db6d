/// @file rearrangements.hpp  The contact-change tests of a stored packing as one workflow: the
/// setup checked once (test, shear component, what the shear holds, the thresholds and ranges),
/// the force-balance check of the state, the compression or shear test
/// (packing/rearrangements.hpp) and its report as a field table. What `granvox rearrangements`
/// and `granvox.rearrangements` both call.
#pragma once

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>

#include "granvox/core/clock.hpp"
#include "granvox/core/enum_names.hpp"
#include "granvox/core/fields.hpp"
#include "granvox/core/parameter_error.hpp"
#include "granvox/io/error.hpp"
#include "granvox/io/stored_model.hpp"
#include "granvox/packing/rearrangements.hpp"
#include "granvox/tensor/voigt.hpp"
#include "granvox/workflow/minimizer_setup.hpp"

namespace granvox::workflow {

/// Which contact-change test: pressure increments or simple shear.
enum class rearrangement_test { compress, shear };

inline constexpr enum_names<rearrangement_test, 2> rearrangement_test_names{
    "test", {{{rearrangement_test::compress, "compress"}, {rearrangement_test::shear, "shear"}}}};

/// What the shear test holds besides the cell or wall shape (rearrangement_params::hold_pressure).
enum class shear_hold { volume, pressure };

inline constexpr enum_names<shear_hold, 2> shear_hold_names{
    "hold", {{{shear_hold::volume, "volume"}, {shear_hold::pressure, "pressure"}}}};

/// A rearrangement test as the CLI and Python name it: the test, the shear component ("xy",
/// ...), the hold ("volume" or "pressure") and the parameters (the relaxation included).
struct rearrangement_setup {
    std::string test = "compress", shear = "xy", hold = "volume";
    bool hold_given = false; ///< the hold was asked for (it applies to the shear test only)
    rearrangement_params<double> prm;
};

/// Throws parameter_error, naming the parameter, for a setup that cannot
/// run: an unknown test or hold, a threshold, increment or strain that is not positive and
/// finite, ranges in the wrong order, a precision outside (0, 1), a hold for the compression
/// test.
inline void check_rearrangement_setup(const rearrangement_setup& s) {
    const auto test = rearrangement_test_names.parse_option("test", s.test);
    const auto positive = require_positive;
    positive("threshold", s.prm.threshold);
    positive("dp_min", s.prm.dp_min);
    positive("dp_max", s.prm.dp_max);
    positive("gamma_start", s.prm.gamma_start);
    positive("gamma_max", s.prm.gamma_max);
    if (s.prm.increments < 1)
        throw parameter_error("{increments} must be >= 1");
    if (s.prm.dp_max < s.prm.dp_min)
        throw parameter_error("{dp_max} must be >= {dp_min}");
    if (s.prm.gamma_max < s.prm.gamma_start)
        throw parameter_error("{gamma_max} must be >= {gamma_start}");
    if (!(s.prm.precision > 0 && s.prm.precision < 1))
        throw parameter_error("{precision} must lie in (0, 1)");
    shear_hold_names.parse_option("hold", s.hold);
    if (s.hold_given && test != rearrangement_test::shear)
        throw parameter_error("{hold} applies to {test} shear only");
}

namespace detail {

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

} // namespace detail

/// The report of a rearrangement test.
struct rearrangement_report {
    std::vector<field> table; ///< the fields of `granvox rearrangements --json`, in order
    bool ok = true;           ///< the test finished
    std::string diagnosis;    ///< why not
};

/// Runs the test of `setup` (checked first) on scene s at its relaxed state x, the packing
/// `group` of `file` with boundary `boundary`. Throws io::input_error when x is not at force
/// balance (max force above 1e3 times the relaxation's criterion), parameter_error for a
/// shear component the dimension has not.
template <contact_changes_possible Scene>
rearrangement_report rearrangements(Scene& s, const Eigen::VectorXd& x,
                                    const rearrangement_setup& setup, const std::string& boundary,
                                    const std::string& file, const std::string& group) {
    constexpr int D = Scene::dim;
    const auto t0 = std::chrono::steady_clock::now();
    check_rearrangement_setup(setup);
    const auto test = rearrangement_test_names.parse_option("test", setup.test);
    rearrangement_params<double> prm = setup.prm;
    if (test == rearrangement_test::shear) {
        int m = -1;
        for (int k = D; k < voigt_size<D>; ++k)
            if (voigt_label<D>(k) == setup.shear)
                m = k;
        if (m < 0)
            throw parameter_error("{shear} must be " + std::string(D == 3 ? "yz, xz or xy" : "xy") +
                                  " in " + std::to_string(D) + "D, got '" + setup.shear + "'");
        prm.shear = m;
        prm.hold_pressure =
            shear_hold_names.parse_option("hold", setup.hold) == shear_hold::pressure;
    }
    Scene s0 = s;
    const double max_force =
        io::require_force_balance(s0, x, 1e3 * prm.relax.force_tol, file, group,
                                  "contact changes are measured from a relaxed state");
    rearrangement_report out;
    field_writer w(out.table);
    w.text("test", setup.test);
    w.text("boundary", boundary);
    w.count("dimension", D);
    w.count("grains", long(s.size()));
    w.number("pressure", s0.pressure(x));
    w.number("max_force", max_force);
    w.number("threshold", prm.threshold);
    if (test == rearrangement_test::compress) {
        const auto r = compression_test(s, x, prm);
        out.ok = r.ok;
        out.diagnosis = r.diagnosis;
        w.flag("changed", r.changed);
        w.number("dp_b", r.changed ? r.dp_b : std::nan(""));
        w.number("dp_last_unchanged", r.dp_last_unchanged);
        w.count("increment", r.increment);
        w.count("increments", prm.increments);
        w.number("dp_min", prm.dp_min);
        w.number("dp_max", prm.dp_max);
        w.number("pressure_reached", r.changed ? r.pressure_reached : std::nan(""));
        detail::change_fields<D>(w, r.changes);
        w.count("relaxations", r.relaxations);
    } else {
        const auto r = shear_test(s, x, prm);
        out.ok = r.ok;
        out.diagnosis = r.diagnosis;
        w.text("shear", setup.shear);
        w.text("hold", setup.hold);
        w.flag("changed", r.changed);
        w.number("dgamma_b", r.changed ? r.gamma_b : std::nan(""));
        w.number("dgamma_lower", r.lower);
        w.number("precision", prm.precision);
        w.number("gamma_max", prm.gamma_max);
        w.number("pressure_at_dgamma_b", r.changed ? r.pressure_b : std::nan(""));
        detail::change_fields<D>(w, r.changes);
        w.count("relaxations", r.relaxations);
        w.count("relax_iterations", r.iterations);
    }
    w.flag("ok", out.ok);
    w.text("diagnosis", out.diagnosis);
    w.number("seconds", seconds_since(t0));
    return out;
}

/// A rearrangement report of a stored model, with its group, dimension and boundary.
struct stored_rearrangement_report {
    rearrangement_report report;
    std::string group, boundary;
    int dim = 0;
};

/// Reads the model in group `path` of `file` (io::with_stored_model: `dim` 0 for either, else
/// the one expected) and runs the test of `setup` (checked first) on it. Throws io::input_error
/// for a model whose contacts never change (a spring network) and as rearrangements() does.
inline stored_rearrangement_report rearrangements_of_stored(const std::string& file,
                                                            const std::string& path, int dim,
                                                            const rearrangement_setup& setup) {
    check_rearrangement_setup(setup);
    return io::with_stored_model(
        file, path, dim,
        [&](auto& s, const Eigen::VectorXd& x, const auto& rec,
            const std::string& group) -> stored_rearrangement_report {
            using scene_type = std::decay_t<decltype(s)>;
            if constexpr (contact_changes_possible<scene_type>)
                return {rearrangements(s, x, setup, rec.boundary, file, group), group, rec.boundary,
                        scene_type::dim};
            else
                throw io::input_error(file, "'" + group + "' holds a " + io::model_name(rec) +
                                                ", whose contacts never change: "
                                                "rearrangements needs a packing");
        });
}

} // namespace granvox::workflow
