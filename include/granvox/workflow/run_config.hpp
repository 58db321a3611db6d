/// @file run_config.hpp  The configuration of `granvox run` (docs/FORMAT.md, "Run
/// configuration"): JSON read by nlohmann-json, every field checked with its path and the allowed
/// values in the message, unknown fields refused, and the canonical form stored with the run.
/// Library code, so that `granvox run`, `granvox.run` and the fuzz harness (fuzz/harnesses.cpp)
/// parse exactly the same.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "granvox/io/error.hpp"
#include "granvox/io/strict_json.hpp"
#include "granvox/potential/names.hpp"
#include "granvox/workflow/jam_sweep.hpp"
#include "granvox/workflow/measure_setup.hpp"

namespace granvox::workflow {

/// The embedded default configuration: `granvox run` without CONFIG (the README's main job).
inline constexpr const char* default_config = R"({
  "dimension": 2,
  "boundary": "pbc",
  "potential": "harmonic",
  "n": [16, 32, 64],
  "seeds": {"first": 1, "count": 8},
  "pressures": {"min": 1e-6, "max": 1e-2, "count": 9},
  "protocol": "fast",
  "minimizer": {"name": "fire2", "tol": 1e-14, "dt": 0.05},
  "moduli": {"method": "linear", "definition": "stress", "convention": "paper"},
  "out": "run.h5"
})";

/// A configuration, checked: what every member is made from.
struct run_config {
    jam_setup setup;    ///< dim, potential, protocol, minimiser, boundary (n, seed: per member)
    std::vector<int> n; ///< grain numbers
    std::uint64_t first_seed = 1;
    int seeds = 1;
    double pmin = 0, pmax = 0;
    int pressures = 1;
    elastic::measure_params<double> mod;
    std::string out;       ///< store path from the file ("out"), if any
    std::string canonical; ///< the configuration with every default filled in, "out" left out
};

/// Reads the configuration fields of one JSON object, each checked, and refuses unknown ones.
class config_reader {
  public:
    config_reader(const nlohmann::json& j, std::string file, std::string prefix = "")
        : j_(j), file_(std::move(file)), prefix_(std::move(prefix)) {
        if (!j_.is_object())
            fail(prefix_.empty() ? "the configuration" : "field '" + prefix_ + "'",
                 "must be a JSON object");
    }

    [[noreturn]] void fail(const std::string& what, const std::string& why) const {
        throw io::input_error(file_, what + " " + why);
    }
    std::string field(const std::string& key) const { return "field '" + prefix_ + key + "'"; }

    const nlohmann::json* find(const std::string& key) {
        seen_.insert(key);
        const auto it = j_.find(key);
        return it == j_.end() ? nullptr : &*it;
    }
    std::string text(const std::string& key, const std::string& fallback) {
        const auto* v = find(key);
        if (!v)
            return fallback;
        if (!v->is_string())
            fail(field(key), "must be a string, got " + v->dump());
        return v->get<std::string>();
    }
    template <class E, std::size_t K>
    std::string choice(const std::string& key, const enum_names<E, K>& names,
                       const std::string& fallback) {
        const std::string s = text(key, fallback);
        try {
            names.parse(s);
        } catch (const std::invalid_argument&) {
            fail(field(key), "must be " + names.expected() + ", got '" + s + "'");
        }
        return s;
    }
    long integer(const std::string& key, long fallback, long lo, long hi) {
        const auto* v = find(key);
        if (!v)
            return fallback;
        if (!v->is_number_integer())
            fail(field(key), "must be an integer, got " + v->dump());
        const long x = v->get<long>();
        if (x < lo || x > hi)
            fail(field(key), "must be in " + std::to_string(lo) + " ... " + std::to_string(hi) +
                                 ", got " + std::to_string(x));
        return x;
    }
    double positive(const std::string& key, double fallback) {
        const auto* v = find(key);
        if (!v)
            return fallback;
        if (!v->is_number() || !std::isfinite(v->get<double>()) || !(v->get<double>() > 0))
            fail(field(key), "must be a positive finite number, got " + v->dump());
        return v->get<double>();
    }
    config_reader object(const std::string& key) {
        const auto* v = find(key);
        static const nlohmann::json empty = nlohmann::json::object();
        return config_reader(v ? *v : empty, file_, prefix_ + key + ".");
    }
    const nlohmann::json& json() const { return j_; }
    /// Refuses fields that were not asked for (misspelt names would otherwise be ignored).
    void finish() const {
        for (const auto& [key, value] : j_.items())
            if (!seen_.count(key)) {
                std::string known;
                for (const auto& k : seen_)
                    known += (known.empty() ? "" : ", ") + k;
                fail(field(key), "is not a configuration field (known here: " + known + ")");
            }
    }

  private:
    const nlohmann::json& j_;
    std::string file_, prefix_;
    std::set<std::string> seen_;
};

/// Parses and checks a configuration; io::input_error (exit 2) names the file and the field.
inline run_config parse_config(const std::string& text, const std::string& file) {
    const nlohmann::json j = io::parse_strict_json(text, file);
    config_reader r(j, file);
    run_config c;
    jam_setup& o = c.setup;
    o.dim = int(r.integer("dimension", 2, 2, 3));
    o.b.kind_name = r.choice("boundary", model::packing_boundary_names, "pbc");
    o.b.shape_name = r.choice("shape", voxel_shape_names, "cubic");
    o.potential = r.text("potential", "harmonic");
    if (!names_potential(o.potential))
        r.fail(r.field("potential"),
               "must be " + potential_choices() + ", got '" + o.potential + "'");
    if (!model::boundary_takes(o.b.kind_name, o.potential))
        r.fail(r.field("potential"), "must be " + model::boundary_potentials(o.b.kind_name) +
                                         " with walls (boundary " + o.b.kind_name + ")");
    if (!model::boundary_walled(o.b.kind_name) && o.b.shape_name != "cubic")
        r.fail(r.field("shape"), "describes voxels (boundary fix or flex)");
    if (o.dim == 2 && o.b.shape_name != "cubic")
        r.fail(r.field("shape"), "must be cubic in 2D");
    o.protocol = r.choice("protocol", jamming_protocol_names, jam_setup{}.protocol);
    if (o.protocol == "enthalpy" && !model::boundary_has_cell_scale(o.b.kind_name))
        r.fail(r.field("protocol"), "must be fast or paper with walls (boundary " + o.b.kind_name +
                                        "); enthalpy needs boundary pbc");
    {
        const auto* v = r.find("n");
        if (!v || !v->is_array() || v->empty())
            r.fail(r.field("n"), "must be a non-empty list of grain numbers, e.g. [16, 32]");
        for (const auto& e : *v) {
            if (!e.is_number_integer() || e.get<long>() < 2 || e.get<long>() % 2 ||
                e.get<long>() > 1'000'000)
                r.fail(r.field("n"), "must hold even integers from 2 to 10^6, got " + e.dump());
            if (std::find(c.n.begin(), c.n.end(), e.get<int>()) != c.n.end())
                r.fail(r.field("n"), "lists " + e.dump() + " twice");
            c.n.push_back(e.get<int>());
        }
    }
    {
        config_reader s = r.object("seeds");
        c.first_seed = std::uint64_t(s.integer("first", 1, 0, 1L << 62));
        c.seeds = int(s.integer("count", 1, 1, 1'000'000));
        s.finish();
    }
    {
        config_reader p = r.object("pressures");
        c.pmin = p.positive("min", 1e-7);
        c.pmax = p.positive("max", 1e-2);
        c.pressures = int(p.integer("count", 30, 1, 10'000));
        if (c.pressures > 1 && !(c.pmax > c.pmin))
            p.fail(p.field("max"), "must be above pressures.min when pressures.count > 1");
        p.finish();
    }
    {
        config_reader m = r.object("minimizer");
        o.m.name = m.choice("name", minimize::method_names, "fire2");
        o.m.choice.force_tol = m.positive("tol", 1e-14);
        o.m.choice.dt0 = m.positive("dt", 0.05);
        m.finish();
    }
    moduli_names names;
    {
        config_reader m = r.object("moduli");
        names.method = m.choice("method", elastic::method_names, "linear");
        names.definition = m.choice("definition", elastic::definition_names, "stress");
        names.convention = m.choice("convention", convention_names, "paper");
        names.scheme = m.choice("scheme", elastic::difference_names, "forward");
        c.mod.finite.gamma = m.positive("step", elastic::finite_strain_params<double>{}.gamma);
        m.finish();
    }
    c.out = r.text("out", "");
    r.finish();
    // The shared checks of jam and sweep (they pass after the checks above; they also parse).
    o.n = c.n.front();
    o.pressure = c.pmin;
    check_jam_setup(o);
    finish_moduli_options(names, c.mod);
    c.mod.finite.relax = o.m.choice;
    nlohmann::json canon = {
        {"dimension", o.dim},
        {"boundary", o.b.kind_name},
        {"shape", o.b.shape_name},
        {"potential", o.potential},
        {"protocol", o.protocol},
        {"n", c.n},
        {"seeds", {{"first", c.first_seed}, {"count", c.seeds}}},
        {"pressures", {{"min", c.pmin}, {"max", c.pmax}, {"count", c.pressures}}},
        {"minimizer", {{"name", o.m.name}, {"tol", o.m.choice.force_tol}, {"dt", o.m.choice.dt0}}},
        {"moduli",
         {{"method", names.method},
          {"definition", names.definition},
          {"convention", names.convention},
          {"scheme", names.scheme},
          {"step", c.mod.finite.gamma}}}};
    c.canonical = canon.dump();
    return c;
}

} // namespace granvox::workflow
