/// @file rearrangements.hpp  How far a packing can be pushed before its contact network changes
/// (the paper's Sec. III A and Fig. 3): the contacts of two states compared (made and broken,
/// grain-grain and grain-wall), the compression test (the smallest pressure increment dp_b over
/// log-spaced increments, each from the original state) and the shear test (the smallest simple
/// shear dgamma_b, bracketed by doubling and bisected to a stated relative precision). Every
/// strained or compressed state is relaxed to the force tolerance before its contacts are read.
///
/// A pair is a contact when its overlap delta = 1 - r / sigma exceeds a threshold (default 1e-12).
/// Overlaps are computed from coordinates of size ~1 to round-off ~1e-16, and a contact of a
/// packing relaxed to max force 1e-14 carries a force ~delta (harmonic): a rattler resting on a
/// neighbour overlaps it by ~1e-14, the weakest real contacts at p = 1e-7 by ~1e-9. A contact
/// that forms or breaks continuously crosses the threshold t at a strain shifted by
/// t / (d delta / d gamma), ~t / p of the strain, so t must also stay well below p times the
/// bisection's precision. docs/PHYSICS.md (section 4.5) measures that window at the paper's
/// p_t = 1e-7 (tools/threshold_check.py): 1e-13 to 1e-12, with 1e-11 already moving answers.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "granvox/energy/contact.hpp"
#include "granvox/minimize/choice.hpp"
#include "granvox/packing/jamming.hpp"
#include "granvox/tensor/voigt.hpp"

namespace granvox {

/// A contact as a sortable key: grain i, partner j (i <= j; -1 for a wall), the wall face (-1
/// for a pair) and j's image shift relative to i (zero in walls).
template <int D>
using contact_key = std::array<int, 3 + D>;

/// The key of contact c, with the pair ordered i <= j (the image negated when swapped, and for a
/// grain with its own image the lexicographically larger of +n, -n).
template <int D, class T>
contact_key<D> key_of(const contact<D, T>& c) {
    contact_key<D> k{c.i, c.j, c.wall() ? c.face : -1};
    std::array<int, D> image{}, flipped{};
    for (int a = 0; a < D; ++a) {
        image[std::size_t(a)] = c.image[a];
        flipped[std::size_t(a)] = -c.image[a];
    }
    if (!c.wall() && (c.j < c.i || (c.j == c.i && flipped > image))) {
        k[0] = c.j;
        k[1] = c.i;
        image = flipped;
    }
    std::copy(image.begin(), image.end(), k.begin() + 3);
    return k;
}

/// The sorted keys of the contacts whose overlap exceeds `threshold`.
template <int D, class T>
std::vector<contact_key<D>> contact_keys(const std::vector<contact<D, T>>& contacts, T threshold) {
    std::vector<contact_key<D>> out;
    for (const auto& c : contacts)
        if (c.overlap > threshold)
            out.push_back(key_of(c));
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

/// How the contacts of a state differ from those of a reference state.
template <int D>
struct contact_changes {
    std::vector<contact_key<D>> broken;    ///< in the reference, not in the state
    std::vector<contact_key<D>> made;      ///< in the state, not in the reference
    long broken_walls = 0, made_walls = 0; ///< of which grain-wall contacts

    long count() const { return long(broken.size() + made.size()); }
    bool any() const { return count() > 0; }
};

/// The contacts broken and made from `before` to `after` (both sorted, contact_keys).
template <int D>
contact_changes<D> compare_contacts(const std::vector<contact_key<D>>& before,
                                    const std::vector<contact_key<D>>& after) {
    contact_changes<D> out;
    std::set_difference(before.begin(), before.end(), after.begin(), after.end(),
                        std::back_inserter(out.broken));
    std::set_difference(after.begin(), after.end(), before.begin(), before.end(),
                        std::back_inserter(out.made));
    for (const auto& k : out.broken)
        out.broken_walls += k[1] < 0;
    for (const auto& k : out.made)
        out.made_walls += k[1] < 0;
    return out;
}

/// Settings of the compression and shear tests.
template <class T>
struct rearrangement_params {
    T threshold = T(1e-12); ///< overlap above which a pair counts as a contact
    // Compression: increments dp log-spaced from dp_min to dp_max, each applied to the original
    // state (pressure p_0): compressed to p_0 + dp by the fast jamming protocol (affine
    // dilations, cell shape or wall shape held, from below in steps of dphi / phi = D dp).
    T dp_min = T(1e-8), dp_max = T(1e-1);
    int increments = 100;
    // Shear: simple shear of Voigt component `shear` (-1: xy) by gamma, the first bracket
    // [gamma_start / 2, gamma_start], doubled until the contacts change or gamma_max is passed,
    // then bisected until (upper - lower) <= precision * upper.
    int shear = -1;
    T gamma_start = T(1e-8), gamma_max = T(1), precision = T(1e-3);
    /// What the shear holds besides the cell or wall shape: the volume (false: simple shear as
    /// the paper applies it, which can unjam an anisotropic packing near jamming) or the pressure
    /// (true: the shear continued from the last state without a change in increments that keep
    /// the packing jammed, each brought back to p_0 within pressure_tolerance * p_0 by the fast
    /// jamming protocol, dilating the sheared cell or growing the grains in the sheared walls).
    bool hold_pressure = false;
    /// The relaxation of every state (damped Newton to max force 1e-14), and how close a
    /// compression comes to p_0 + dp: within pressure_tolerance * dp (a shear holding the
    /// pressure: to p_0 within pressure_tolerance * p_0).
    minimize::choice<T> relax{.which = minimize::method::newton};
    T pressure_tolerance = T(1e-3);
};

/// The fast jamming protocol set to take a relaxed state to `target` within a relative
/// `tolerance`, in steps dphi / phi = min(1e-2, growth), every state relaxed by `relax`: how both
/// tests change the pressure.
template <class T>
jamming_params<T> pressure_approach(const minimize::choice<T>& relax, T target, T tolerance,
                                    T growth) {
    jamming_params<T> jp;
    jp.protocol = jamming_protocol::fast;
    jp.minimiser = relax;
    jp.target_pressure = target;
    jp.tolerance = tolerance;
    jp.fast_growth = std::min(T(1e-2), growth);
    jp.centre = false; // the contacts are compared by image shift with the original state's
    return jp;
}

/// Outcome of the compression test.
template <int D, class T>
struct compression_result {
    bool ok = true;             ///< every compression reached its pressure
    bool changed = false;       ///< some increment changed the contacts
    T pressure = 0;             ///< p_0, of the original state
    T dp_b = 0;                 ///< the smallest increment that changed them (when changed)
    T dp_last_unchanged = 0;    ///< the increment before it (0 if it was the first)
    int increment = -1;         ///< its index among the increments
    T pressure_reached = 0;     ///< the pressure of the state at dp_b
    contact_changes<D> changes; ///< at dp_b
    long relaxations = 0;       ///< minimisations, summed over the compressions
    std::string diagnosis;      ///< why not ok
};

/// Whether the contacts of Scene can change: some term's contacts come and go with the state (a
/// packing; a spring network's bonds never change).
template <class Scene>
concept contact_changes_possible = Scene::has_contact_terms;

/// The compression test of scene s at its relaxed state x (docs/PHYSICS.md, section 4.5).
template <contact_changes_possible Scene>
compression_result<Scene::dim, typename Scene::scalar>
compression_test(const Scene& s, const typename Scene::dof_vector& x,
                 const rearrangement_params<typename Scene::scalar>& prm = {}) {
    constexpr int D = Scene::dim;
    using T = typename Scene::scalar;
    using std::pow;
    if (prm.increments < 1 || !(prm.dp_min > T(0)) || !(prm.dp_max >= prm.dp_min))
        throw std::invalid_argument("compression test: needs increments >= 1 and "
                                    "0 < dp_min <= dp_max");
    compression_result<D, T> out;
    Scene s0 = s;
    out.pressure = s0.pressure(x);
    const auto before = contact_keys(s0.contacts(x), prm.threshold);
    for (int k = 0; k < prm.increments; ++k) {
        const T dp = prm.increments == 1
                         ? prm.dp_min
                         : prm.dp_min * pow(prm.dp_max / prm.dp_min, T(k) / T(prm.increments - 1));
        Scene sc = s;
        typename Scene::dof_vector y = x;
        // Approached from below in steps of dphi / phi = D dp: the bulk modulus of a harmonic
        // packing near jamming is O(0.1-1) in these units, so a step raises p by about D B dp
        // and the target is bracketed after a few steps without overshooting it by much (the
        // protocol's default 1 % steps would take a packing at 1e-7 to ~1e-3 and back).
        const T target = out.pressure + dp;
        const auto r = jam(
            sc, y,
            pressure_approach(prm.relax, target, prm.pressure_tolerance * dp / target, T(D) * dp));
        out.relaxations += r.steps;
        if (!r.converged) {
            out.ok = false;
            out.diagnosis = "compression by dp = " + std::to_string(double(dp)) +
                            " did not reach its pressure: " + r.diagnosis;
            return out;
        }
        auto changes = compare_contacts<D>(before, contact_keys(sc.contacts(y), prm.threshold));
        if (changes.any()) {
            out.changed = true;
            out.dp_b = dp;
            out.increment = k;
            out.pressure_reached = r.pressure;
            out.changes = std::move(changes);
            return out;
        }
        out.dp_last_unchanged = dp;
    }
    return out;
}

/// Outcome of the shear test.
template <int D, class T>
struct shear_result {
    bool ok = true;       ///< every relaxation converged
    bool changed = false; ///< the contacts changed at some gamma <= gamma_max
    T gamma_b = 0;        ///< the upper end of the final bracket: contacts changed there
    T lower = 0;          ///< its lower end: contacts unchanged there
    int shear = 0;        ///< the Voigt component sheared
    /// The pressure of the relaxed state at gamma_b. Simple shear holds the volume, and a
    /// packing near jamming whose pressure couples to the shear (an anisotropic one) unjams when
    /// gamma reaches ~p / |dp/dgamma|: its contacts then break together and this is ~0. Held at
    /// p_0 with rearrangement_params::hold_pressure.
    T pressure_b = 0;
    bool hold_pressure = false; ///< the pressure was held, not the volume
    contact_changes<D> changes; ///< at gamma_b
    long relaxations = 0, iterations = 0;
    std::string diagnosis; ///< why not ok
};

/// The shear test of scene s at its relaxed state x: x -> F x with F = I + Gamma_m^T (gamma),
/// the simple shear of Voigt component m (elementary_strain), then relaxed (docs/PHYSICS.md,
/// section 4.5). The contacts may change and change back as gamma grows; the bisection finds a
/// change inside the first bracket [gamma / 2, gamma] of the doubling where they differ.
template <contact_changes_possible Scene>
shear_result<Scene::dim, typename Scene::scalar>
shear_test(const Scene& s, const typename Scene::dof_vector& x,
           const rearrangement_params<typename Scene::scalar>& prm = {}) {
    constexpr int D = Scene::dim;
    using T = typename Scene::scalar;
    const int m = prm.shear < 0 ? voigt_size<D> - 1 : prm.shear;
    if (m < D || m >= voigt_size<D>)
        throw std::invalid_argument("shear test: Voigt component " + std::to_string(m + 1) +
                                    " is not a shear");
    if (!(prm.gamma_start > T(0)) || !(prm.gamma_max >= prm.gamma_start) ||
        !(prm.precision > T(0)) || !(prm.precision < T(1)))
        throw std::invalid_argument("shear test: needs 0 < gamma_start <= gamma_max and "
                                    "0 < precision < 1");
    shear_result<D, T> out;
    out.shear = m;
    out.hold_pressure = prm.hold_pressure;
    Scene s0 = s;
    const auto before = contact_keys(s0.contacts(x), prm.threshold);
    const T p0 = s0.pressure(x);
    // A state on the way: the scene (its cell or walls sheared and, with the pressure held,
    // dilated), its degrees of freedom, its strain and (pressure held) d ln V / d gamma of the
    // increment that led to it.
    struct state {
        Scene s;
        typename Scene::dof_vector y;
        T gamma, rate = 0;
        bool held = true; ///< at p_0 (false: the pressure jumped across it, see hold)
    };
    // Shears st by dg more (simple shears of one component add: Gamma(a) Gamma(b) = 0) and
    // relaxes it; false on failure.
    auto shear_by = [&](state& st, T dg) {
        st.s.deform(st.y,
                    mat<D, T>(mat<D, T>::Identity() + elementary_strain<D, T>(m, dg).transpose()));
        st.gamma += dg;
        const auto r = minimize::run(st.s, st.y, prm.relax);
        ++out.relaxations;
        out.iterations += r.iterations;
        if (!r.converged()) {
            out.ok = false;
            out.diagnosis = "relaxation at gamma = " + std::to_string(double(st.gamma)) +
                            " did not converge: " + r.diagnosis;
        }
        return r.converged();
    };
    // Brings st back to p_0 by the fast jamming protocol, in steps of dphi / phi ~ D |p - p_0|
    // (at least D p_0): the distance to p_0 in fraction is about |p - p_0| / B, B = O(0.1-1).
    auto hold = [&](state& st) {
        using std::abs;
        auto jp = pressure_approach(prm.relax, p0, prm.pressure_tolerance,
                                    T(D) * std::max(p0, abs(st.s.pressure(st.y) - p0)));
        // A rearrangement can make p jump across p_0 as the fraction changes: the protocol then
        // never meets its tolerance. After 2000 steps the state is kept as it is, marked not
        // held, and its contacts decide (they have changed, or the test fails).
        jp.max_steps = 2000;
        const auto j = jam(st.s, st.y, jp);
        out.relaxations += j.steps;
        out.iterations += j.minimizer_iterations;
        if (!j.converged && j.steps >= jp.max_steps) {
            st.held = false;
            return true;
        }
        if (!j.converged) {
            out.ok = false;
            out.diagnosis = "holding the pressure at gamma = " + std::to_string(double(st.gamma)) +
                            " failed: " + j.diagnosis;
        }
        return j.converged;
    };
    // The state at gamma. Volume held: the original state sheared by gamma in one step. Pressure
    // held: continued from `lower` (the last state without a change) in increments, as a
    // quasi-static shear at fixed pressure would go: each increment dg dilates by
    // exp(rate dg / D), the volume change per strain of the increment before (the linear
    // prediction of the dilation that holds p), shears, relaxes and brings the state back to p_0.
    // An increment after which the packing has unjammed anyway (p < p_0 / 100) is halved and
    // tried again, so that the path never leaves the jammed packings: re-jamming an unjammed one
    // would give it a new network whatever the shear. Below 1e-3 of the bracket precision the
    // increment is taken as it is (the packing then unjams at fixed pressure too).
    state lower{s, x, T(0)};
    auto state_at = [&](T gamma, state& st) {
        if (!prm.hold_pressure) {
            st = state{s, x, T(0)};
            return shear_by(st, gamma);
        }
        st = lower;
        T step = gamma - st.gamma;
        const T smallest = T(1e-3) * prm.precision * gamma;
        while (st.gamma < gamma) {
            using std::exp;
            using std::log;
            const T dg = std::min(step, gamma - st.gamma);
            state trial = st;
            trial.s.dilate(trial.y, exp(st.rate * dg / T(D)));
            if (!shear_by(trial, dg))
                return false;
            if (trial.s.pressure(trial.y) < p0 / T(100) && dg > smallest) {
                step = dg / T(2);
                continue;
            }
            if (!hold(trial))
                return false;
            if (!trial.held) {
                st = std::move(trial);
                return true;
            }
            trial.rate = log(trial.s.volume(trial.y) / st.s.volume(st.y)) / dg;
            st = std::move(trial);
            step = T(2) * dg;
        }
        return true;
    };
    // The contact changes and the pressure at gamma; false on failure.
    state st{s, x, T(0)};
    auto changes_at = [&](T gamma, contact_changes<D>& ch, T& pressure) {
        if (!state_at(gamma, st))
            return false;
        ch = compare_contacts<D>(before, contact_keys(st.s.contacts(st.y), prm.threshold));
        pressure = st.s.pressure(st.y);
        if (!st.held && !ch.any()) {
            out.ok = false;
            out.diagnosis =
                "the pressure jumps across p_0 near gamma = " + std::to_string(double(st.gamma)) +
                " with the contacts unchanged";
            return false;
        }
        return true;
    };
    contact_changes<D> ch;
    T gamma = prm.gamma_start, pressure = 0;
    for (;;) {
        if (!changes_at(gamma, ch, pressure))
            return out;
        if (ch.any())
            break;
        out.lower = gamma;
        lower = st;
        if (gamma >= prm.gamma_max)
            return out; // unchanged up to gamma_max
        gamma = std::min(T(2) * gamma, prm.gamma_max);
    }
    out.changed = true;
    out.gamma_b = gamma;
    out.changes = ch;
    out.pressure_b = pressure;
    while (out.gamma_b - out.lower > prm.precision * out.gamma_b) {
        const T mid = (out.lower + out.gamma_b) / T(2);
        if (!changes_at(mid, ch, pressure))
            return out;
        if (ch.any()) {
            out.gamma_b = mid;
            out.changes = ch;
            out.pressure_b = pressure;
        } else {
            out.lower = mid;
            lower = st;
        }
    }
    return out;
}

} // namespace granvox
