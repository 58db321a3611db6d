/// @file crystal_networks.hpp  The paper's crystal spring networks (Appendix D): each crystal's
/// unit cell replicated into a copies^3 supercell, its atoms joined by two-sided springs along the
/// bonds CrystalNN found (io/crystal_structures.hpp), rest lengths the initial lengths; the network
/// is brought to each target pressure by an enthalpy minimisation (packing/enthalpy.hpp) and its C
/// measured by linear response. What the paper leaves open is a parameter here (docs/ELASTIC.md,
/// "Crystal spring networks"):
/// - bonds: the union of CrystalNN's per-site lists (a bond where either end lists the other) or
///   their intersection (both ends);
/// - stiffness: the paper's potential U = eps/2 (1 - r/r0)^2 with one eps for every bond, so
///   k = eps / r0^2 and short bonds are stiffer, or one k for every bond;
/// - the unit of length (so of p): the mean rest length of the network's bonds, eps = 1, so a
///   pressure is in eps / <r0>^3 (the supercell's Angstrom are reported as length_unit);
/// - relaxed (linear response) and affine (no relaxation of the atoms) moduli, both reported.
///
///   const auto crystals =
///   granvox::io::read_crystal_structures("data/crystal_networks_2015.json.gz");
///   granvox::workflow::crystal_network_params prm;     // 2x2x2, union, eps/r0^2, p 0 and
///   1e-7..1e-3 const auto r = granvox::workflow::measure_crystal_network(crystals[0], prm);
///   r.at[1].report.a.A_G;                              // A_G at the first target pressure
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "granvox/core/enum_names.hpp"
#include "granvox/elastic/linear_response.hpp"
#include "granvox/elastic/moduli.hpp"
#include "granvox/io/crystal_structures.hpp"
#include "granvox/io/fields.hpp"
#include "granvox/minimize/choice.hpp"
#include "granvox/model/spring_network.hpp"
#include "granvox/packing/enthalpy.hpp"
#include "granvox/tensor/report.hpp"

namespace granvox::workflow {

/// Which of CrystalNN's directed neighbour lists make a bond.
enum class bond_rule { either, both };
inline constexpr enum_names<bond_rule, 2> bond_rule_names{
    "bond rule", {{{bond_rule::either, "union"}, {bond_rule::both, "intersection"}}}};

/// How stiff each spring is.
enum class spring_rule { potential, equal };
inline constexpr enum_names<spring_rule, 2> spring_rule_names{
    "spring stiffness rule",
    {{{spring_rule::potential, "potential"}, {spring_rule::equal, "equal"}}}};

/// Settings of measure_crystal_network().
struct crystal_network_params {
    int copies = 2;                      ///< the supercell is copies^3 unit cells (paper: 2)
    bond_rule bonds = bond_rule::either; ///< union (default) or intersection of the lists
    spring_rule stiffness = spring_rule::potential; ///< k = 1/r0^2 (paper) or k = 1
    /// Target pressures in eps/<r0>^3; 0 measures the network as built (unstressed).
    std::vector<double> pressures = {0, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3};
    /// The enthalpy minimisation: FIRE 2.0 to 1e-14, at most 20 000 steps in each of its up to 8
    /// re-anchored runs (a rigid network takes a few hundred to 2 000; a floppy one creeps).
    minimize::choice<double> relax = [] {
        minimize::choice<double> c;
        c.max_iterations = 20000;
        return c;
    }();
    convention conv = convention::paper; ///< of A_G, A_C
    /// C is positive definite when its smallest eigenvalue exceeds this times its largest |.|.
    double definite_tol = 1e-9;

    /// Throws parameter_error on copies < 1, no pressure, a pressure < 0 or not finite.
    void check() const {
        if (copies < 1 || copies > 8)
            throw parameter_error("{copies} must be 1 ... 8, got " + std::to_string(copies));
        if (pressures.empty())
            throw parameter_error("{pressures} must name at least one pressure");
        for (const double p : pressures)
            if (!(p >= 0) || !std::isfinite(p))
                throw parameter_error("{pressures} must be finite and >= 0, got " +
                                      std::to_string(p));
    }
};

/// A crystal's spring network and where its numbers come from.
struct crystal_network {
    spring_network<3, double> network;
    double length_unit = 1;  ///< Angstrom per unit of length: the mean rest length of the bonds
    long unit_bonds = 0;     ///< bonds of one unit cell (each once)
    long listed_one_way = 0; ///< of those, bonds that only one end's list names
};

namespace detail {

/// (i, j, n) of a bond with i <= j and, for i == j, n lexicographically positive: the one key of
/// the bond that (j, i, -n) also names; `forward` says whether (i, j, n) was already that key.
inline std::tuple<int, int, Eigen::Vector3i, bool> bond_key(int i, int j, Eigen::Vector3i n) {
    bool forward = i < j;
    if (i == j) {
        for (int a = 0; a < 3; ++a)
            if (n[a] != 0) {
                forward = n[a] > 0;
                break;
            }
    }
    if (!forward)
        return {j, i, Eigen::Vector3i(-n), false};
    return {i, j, n, true};
}

inline int floor_div(int a, int b) {
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

} // namespace detail

/// The spring network of crystal `c` (file comment): copies^3 unit cells, node c_index * sites +
/// site, lengths in units of the mean rest length. Throws std::invalid_argument on a crystal
/// without bonds under the rule.
inline crystal_network crystal_spring_network(const io::crystal_structure& c, int copies,
                                              bond_rule rule, spring_rule stiffness) {
    if (copies < 1)
        throw std::invalid_argument("a crystal network needs at least one copy of its cell");
    // Each bond of the unit cell once, with which ends list it.
    struct ends {
        bool forward = false, backward = false;
    };
    std::map<std::tuple<int, int, int, int, int>, ends> listed;
    for (const auto& nb : c.neighbours) {
        const auto [i, j, n, forward] = detail::bond_key(nb.i, nb.j, nb.image);
        ends& e = listed[{i, j, n[0], n[1], n[2]}];
        (forward ? e.forward : e.backward) = true;
    }
    crystal_network out;
    std::vector<std::tuple<int, int, Eigen::Vector3i, double>> unit; // i, j, n, length (A)
    for (const auto& [key, e] : listed) {
        const auto [i, j, n0, n1, n2] = key;
        const bool both = e.forward && e.backward;
        out.listed_one_way += both ? 0 : 1;
        if (rule == bond_rule::both && !both)
            continue;
        const Eigen::Vector3i n(n0, n1, n2);
        unit.emplace_back(i, j, n, (c.position(j, n) - c.position(i)).norm());
    }
    if (unit.empty())
        throw std::invalid_argument(c.material_id + ": no bonds under the " +
                                    std::string(bond_rule_names.name(rule)) + " rule");
    out.unit_bonds = long(unit.size());
    double mean = 0;
    for (const auto& b : unit)
        mean += std::get<3>(b);
    out.length_unit = mean / double(unit.size());

    const Eigen::Matrix3d a = c.lattice / out.length_unit;
    auto net = lattice_network<3, double>(a, c.frac, copies);
    const Eigen::Index sites = c.sites();
    const auto node = [&](const Eigen::Vector3i& cell, int site) {
        return int((cell[0] + copies * (cell[1] + copies * cell[2])) * sites + site);
    };
    for (int cz = 0; cz < copies; ++cz)
        for (int cy = 0; cy < copies; ++cy)
            for (int cx = 0; cx < copies; ++cx) {
                const Eigen::Vector3i cell(cx, cy, cz);
                for (const auto& [i, j, n, length] : unit) {
                    const Eigen::Vector3i t = cell + n;
                    Eigen::Vector3i wrapped, image;
                    for (int d = 0; d < 3; ++d) {
                        image[d] = detail::floor_div(t[d], copies);
                        wrapped[d] = t[d] - copies * image[d];
                    }
                    bond<3, double> b;
                    b.i = node(cell, i);
                    b.j = node(wrapped, j);
                    b.image = image;
                    const Eigen::Vector3d r = net.nodes.col(b.j) +
                                              net.cell.cell() * image.cast<double>() -
                                              net.nodes.col(b.i);
                    b.rest = r.norm();
                    b.stiffness = stiffness == spring_rule::potential ? 1 / (b.rest * b.rest) : 1;
                    net.bonds.push_back(b);
                }
            }
    out.network = std::move(net);
    return out;
}

/// The network at one target pressure.
struct crystal_network_state {
    double target_pressure = 0;
    double pressure = 0;       ///< measured (virial)
    bool relaxed = true;       ///< the enthalpy minimisation converged (always at p = 0)
    std::string diagnosis;     ///< why not, or why the linear response is not ok
    long iterations = 0;       ///< of the enthalpy minimisation
    long zero_pivots = 0;      ///< internal zero modes (beyond the 3 translations)
    long negative_pivots = 0;  ///< H not positive semidefinite: unstable at this pressure
    bool response_ok = false;  ///< linear response without further zero or negative pivots
    voigt_matrix<3, double> C; ///< relaxed, stress definition (the paper's); NaN unless response_ok
    voigt_matrix<3, double> C_affine; ///< the atoms held at the affine positions
    tensor_report<double> report, report_affine;
    bool definite = false; ///< response_ok and C positive definite (definite_tol)
};

/// A crystal's network measured at every target pressure.
struct crystal_network_result {
    std::string material_id, formula;
    int space_group = 0;
    long nodes = 0, bonds = 0;
    long unit_bonds = 0, listed_one_way = 0;
    double length_unit = 1;
    /// Maxwell's count: bonds - 3 (nodes - 1) (the translations removed): below 0 the network has
    /// at least that many zero modes; the cell's 6 strains need 6 more bonds to be held.
    long maxwell_excess = 0;
    std::vector<crystal_network_state> at; ///< one per target pressure, in the given order

    std::string error; ///< why no network could be built or measured ("" if it could)

    /// What the network is, from its first state (p = 0 where the list starts with it):
    /// "failed" (no network, or its minimisation did not converge), "floppy" (zero modes beyond
    /// the translations: linear response reports no C, as for any floppy network), "unstable"
    /// (negative pivots: a saddle, possible where the list starts at p > 0), "no_shear_rigidity"
    /// (C not positive definite: a strain that costs nothing) or "rigid".
    std::string verdict() const {
        if (!error.empty() || at.empty() || !at.front().relaxed)
            return "failed";
        const auto& s = at.front();
        if (s.zero_pivots > 0)
            return "floppy";
        if (s.negative_pivots > 0)
            return "unstable";
        return s.definite ? "rigid" : "no_shear_rigidity";
    }
    /// Whether some state under pressure is a saddle (negative pivots): the zero modes of a
    /// floppy network buckle under compression.
    bool unstable_under_pressure() const {
        for (const auto& s : at)
            if (s.target_pressure > 0 && s.negative_pivots > 0)
                return true;
        return false;
    }
    /// Whether the enthalpy minimisation failed at some pressure.
    bool failed_under_pressure() const {
        for (const auto& s : at)
            if (s.target_pressure > 0 && !s.relaxed)
                return true;
        return false;
    }
};

/// Builds crystal c's network (crystal_spring_network) and measures it at every target pressure
/// of prm, each from the network as built: p = 0 as it is, p > 0 after relax_enthalpy. Throws
/// parameter_error on bad settings (prm.check()).
inline crystal_network_result measure_crystal_network(const io::crystal_structure& c,
                                                      const crystal_network_params& prm) {
    prm.check();
    crystal_network_result out;
    out.material_id = c.material_id;
    out.formula = c.formula;
    out.space_group = c.space_group;
    crystal_network built;
    std::optional<spring_network_scene<3>> as_built; // the model's checks run once, here
    try {
        built = crystal_spring_network(c, prm.copies, prm.bonds, prm.stiffness);
        as_built = built.network.scene();
    } catch (const std::invalid_argument& e) {
        out.error = e.what();
        return out;
    }
    out.nodes = long(built.network.size());
    out.bonds = long(built.network.bonds.size());
    out.unit_bonds = built.unit_bonds;
    out.listed_one_way = built.listed_one_way;
    out.length_unit = built.length_unit;
    out.maxwell_excess = out.bonds - 3 * (out.nodes - 1);
    for (const double pt : prm.pressures) {
        auto scene = *as_built;
        Eigen::VectorXd x = built.network.state();
        crystal_network_state st;
        st.target_pressure = pt;
        if (pt > 0) {
            try {
                const auto r = relax_enthalpy(scene, x, pt, minimize::relaxer(prm.relax));
                st.relaxed = r.converged();
                st.iterations = r.iterations;
                if (!st.relaxed)
                    st.diagnosis = "the enthalpy minimisation: " + r.diagnosis;
            } catch (const std::invalid_argument& e) { // the cell collapsed (det H <= 0)
                st.relaxed = false;
                st.diagnosis = std::string("the enthalpy minimisation: ") + e.what();
            }
            if (!st.relaxed) {
                st.pressure = std::nan("");
                st.C.setConstant(std::nan(""));
                st.C_affine = st.C;
                st.report = st.report_affine = analyse<3, double>(st.C, prm.conv);
                out.at.push_back(std::move(st));
                continue;
            }
        }
        st.pressure = scene.pressure(x);
        const auto lr = elastic::linear_response(scene, x);
        st.zero_pivots = lr.zero_pivots;
        st.negative_pivots = lr.negative_pivots;
        st.response_ok = lr.ok;
        if (!lr.ok && st.diagnosis.empty())
            st.diagnosis = lr.diagnosis;
        st.C_affine =
            elastic::stress_moduli<3, double>(lr.G2_affine, lr.G1, scene.volume(), nullptr);
        // With zero or negative pivots the relaxation term is not defined (a floppy mode that
        // the affine forces excite has no finite response): no C, as linear response says.
        if (lr.ok)
            st.C = lr.C_stress;
        else
            st.C.setConstant(std::nan(""));
        st.report = analyse<3, double>(st.C, prm.conv);
        st.report_affine = analyse<3, double>(st.C_affine, prm.conv);
        const double scale = st.C.cwiseAbs().maxCoeff();
        st.definite = lr.ok && scale > 0 && st.report.min_eigenvalue > prm.definite_tol * scale;
        out.at.push_back(std::move(st));
    }
    return out;
}

/// What `granvox crystal-networks` and `granvox.crystal_networks` run: the structures file, the
/// DFT database to compare with (optional), which crystals, and the settings.
struct crystal_networks_setup {
    std::string structures = "data/crystal_networks_2015.json.gz";
    std::string dft;               ///< data/crystals_2015.json.gz, or "" for none
    std::vector<std::string> only; ///< material ids (empty: every crystal)
    long limit = -1;               ///< at most this many crystals (-1: all)
    crystal_network_params prm;
};

/// One network's row of the report: its counts and verdict, and per target pressure the measured
/// pressure, pivots, A_G, A_C, A^U and min eig C relaxed and affine, and C itself.
inline nlohmann::json crystal_network_json(const crystal_network_result& r) {
    nlohmann::json j = {{"material_id", r.material_id},
                        {"formula", r.formula},
                        {"space_group", r.space_group},
                        {"nodes", r.nodes},
                        {"bonds", r.bonds},
                        {"unit_bonds", r.unit_bonds},
                        {"listed_one_way", r.listed_one_way},
                        {"length_unit", r.length_unit},
                        {"maxwell_excess", r.maxwell_excess},
                        {"verdict", r.verdict()},
                        {"unstable_under_pressure", r.unstable_under_pressure()},
                        {"failed_under_pressure", r.failed_under_pressure()},
                        {"error", r.error}};
    nlohmann::json at = nlohmann::json::array();
    for (const auto& s : r.at) {
        const auto measures = [](const tensor_report<double>& t) {
            return nlohmann::json{{"A_G", io::json_number(t.a.A_G)},
                                  {"A_C", io::json_number(t.a.A_C)},
                                  {"A_U", io::json_number(t.vr.A_U)},
                                  {"G_DC", io::json_number(t.a.G_DC)},
                                  {"B_DC", io::json_number(t.a.B_DC)},
                                  {"min_eigenvalue", io::json_number(t.min_eigenvalue)}};
        };
        at.push_back({{"target_pressure", s.target_pressure},
                      {"pressure", io::json_number(s.pressure)},
                      {"relaxed", s.relaxed},
                      {"iterations", s.iterations},
                      {"zero_pivots", s.zero_pivots},
                      {"negative_pivots", s.negative_pivots},
                      {"response_ok", s.response_ok},
                      {"definite", s.definite},
                      {"diagnosis", s.diagnosis},
                      {"relaxed_moduli", measures(s.report)},
                      {"affine_moduli", measures(s.report_affine)},
                      {"C", io::to_json(field_value(Eigen::MatrixXd(s.C)))}});
    }
    j["at"] = std::move(at);
    return j;
}

namespace detail {
/// Mean and population standard deviation of the finite values.
inline nlohmann::json moments_json(const std::vector<double>& x) {
    double sum = 0, sq = 0;
    long n = 0;
    for (const double v : x)
        if (std::isfinite(v)) {
            sum += v;
            ++n;
        }
    const double mean = n ? sum / double(n) : std::nan("");
    for (const double v : x)
        if (std::isfinite(v))
            sq += (v - mean) * (v - mean);
    return {{"mean", io::json_number(mean)},
            {"std", io::json_number(n ? std::sqrt(sq / double(n)) : std::nan(""))},
            {"count", n}};
}
} // namespace detail

/// Runs setup (every selected crystal, in the file's order), calling progress(done, total) after
/// each, and returns the report: the settings, one row per network (crystal_network_json, with the
/// DFT tensor's A_G, A_C, A^U where setup.dft names the database), and a summary: the networks
/// per verdict, those unstable or failing under pressure, the floppy ones by Maxwell's count (too
/// few bonds) and by geometry (enough bonds, yet zero modes), and A_G, A_C (mean, std) at each
/// pressure over two subsets beside the DFT values of the same crystals: "rigid" (the rigid
/// networks, their states with C positive definite) and "measured" (the networks whose first state
/// has a C, all their states that have one). Throws parameter_error on bad settings or an id in
/// `only` that the file does not hold, io errors as the readers do; a crystal without a network
/// is a row with verdict "failed" and its error.
inline nlohmann::json
crystal_networks_report(const crystal_networks_setup& setup,
                        const std::function<void(std::size_t, std::size_t)>& progress = {}) {
    setup.prm.check();
    if (setup.limit < -1)
        throw parameter_error("{limit} must be -1 (all) or >= 0, got " +
                              std::to_string(setup.limit));
    const auto structures = io::read_crystal_structures(setup.structures);
    std::vector<const io::crystal_structure*> chosen;
    for (const auto& id : setup.only)
        if (std::none_of(structures.begin(), structures.end(),
                         [&](const auto& c) { return c.material_id == id; }))
            throw parameter_error("{only}: " + setup.structures + " holds no crystal '" + id + "'");
    for (const auto& c : structures)
        if (setup.only.empty() ||
            std::find(setup.only.begin(), setup.only.end(), c.material_id) != setup.only.end())
            if (setup.limit < 0 || long(chosen.size()) < setup.limit)
                chosen.push_back(&c);

    std::map<std::string, voigt_matrix<3, double>> dft;
    if (!setup.dft.empty())
        for (const auto& rec : io::read_crystal_db(setup.dft))
            dft[rec.material_id] = rec.elastic_tensor;
    nlohmann::json rows = nlohmann::json::array();
    std::map<std::string, long> verdicts;
    long unstable = 0, failed_under_pressure = 0, floppy_by_counting = 0, floppy_by_geometry = 0;
    // A_G, A_C of the networks and of their DFT tensors, per subset and pressure
    const std::size_t np = setup.prm.pressures.size();
    struct values {
        std::vector<std::vector<double>> ag, ac;
        std::vector<double> dft_ag, dft_ac;
    };
    std::map<std::string, values> subsets;
    for (const char* name : {"rigid", "measured"})
        subsets[name] = {
            std::vector<std::vector<double>>(np), std::vector<std::vector<double>>(np), {}, {}};
    double spread_g = 0, spread_c = 0; // the largest change of A over the pressures, rigid
    for (std::size_t k = 0; k < chosen.size(); ++k) {
        const crystal_network_result r = measure_crystal_network(*chosen[k], setup.prm);
        nlohmann::json row = crystal_network_json(r);
        const std::string verdict = r.verdict();
        ++verdicts[verdict];
        unstable += r.unstable_under_pressure();
        failed_under_pressure += r.failed_under_pressure();
        if (verdict == "floppy")
            ++(r.maxwell_excess < 0 ? floppy_by_counting : floppy_by_geometry);
        std::optional<tensor_report<double>> d;
        if (const auto it = dft.find(r.material_id); it != dft.end()) {
            d = analyse<3, double>(it->second, setup.prm.conv);
            row["dft"] = {{"A_G", io::json_number(d->a.A_G)},
                          {"A_C", io::json_number(d->a.A_C)},
                          {"A_U", io::json_number(d->vr.A_U)}};
        }
        // a subset: the crystals `member` admits, their states that `state` admits; the DFT
        // values of the crystals admitted
        const auto add = [&](values& v, bool member, auto&& state) {
            if (!member)
                return;
            if (d) {
                v.dft_ag.push_back(d->a.A_G);
                v.dft_ac.push_back(d->a.A_C);
            }
            for (std::size_t q = 0; q < np; ++q)
                if (state(r.at[q])) {
                    v.ag[q].push_back(r.at[q].report.a.A_G);
                    v.ac[q].push_back(r.at[q].report.a.A_C);
                }
        };
        add(subsets["rigid"], verdict == "rigid",
            [](const crystal_network_state& s) { return s.definite; });
        add(subsets["measured"], !r.at.empty() && r.at.front().response_ok,
            [](const crystal_network_state& s) { return s.response_ok; });
        if (verdict == "rigid")
            for (std::size_t q = 1; q < np; ++q)
                if (r.at[q].definite) {
                    spread_g =
                        std::max(spread_g, std::abs(r.at[q].report.a.A_G - r.at[0].report.a.A_G));
                    spread_c =
                        std::max(spread_c, std::abs(r.at[q].report.a.A_C - r.at[0].report.a.A_C));
                }
        rows.push_back(std::move(row));
        if (progress)
            progress(k + 1, chosen.size());
    }
    nlohmann::json moments = nlohmann::json::object();
    for (const auto& [name, v] : subsets) {
        nlohmann::json per_pressure = nlohmann::json::array();
        for (std::size_t q = 0; q < np; ++q)
            per_pressure.push_back({{"target_pressure", setup.prm.pressures[q]},
                                    {"A_G", detail::moments_json(v.ag[q])},
                                    {"A_C", detail::moments_json(v.ac[q])}});
        moments[name] = {{"networks", per_pressure}};
        if (!setup.dft.empty())
            moments[name]["dft"] = {{"A_G", detail::moments_json(v.dft_ag)},
                                    {"A_C", detail::moments_json(v.dft_ac)}};
    }
    const nlohmann::json summary = {
        {"networks", chosen.size()},
        {"verdicts", verdicts},
        {"unstable_under_pressure", unstable},
        {"failed_under_pressure", failed_under_pressure},
        {"floppy_by_counting", floppy_by_counting},
        {"floppy_by_geometry", floppy_by_geometry},
        {"subsets", moments},
        {"max_change_over_pressures_rigid", {{"A_G", spread_g}, {"A_C", spread_c}}}};
    return {{"command", "crystal-networks"},
            {"structures", setup.structures},
            {"dft", setup.dft},
            {"copies", setup.prm.copies},
            {"bonds", bond_rule_names.name(setup.prm.bonds)},
            {"stiffness", spring_rule_names.name(setup.prm.stiffness)},
            {"pressures", setup.prm.pressures},
            {"pressure_unit", "eps / <r0>^3, <r0> the mean rest length (length_unit, Angstrom); "
                              "with equal stiffness k = eps / <r0>^2"},
            {"convention", to_string(setup.prm.conv)},
            {"minimizer", minimize::method_names.name(setup.prm.relax.which)},
            {"tol", setup.prm.relax.force_tol},
            {"max_iterations", setup.prm.relax.max_iterations},
            {"networks", rows},
            {"summary", summary}};
}

} // namespace granvox::workflow
