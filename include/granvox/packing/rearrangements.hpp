/// @file rearrangements.hpp  How far a packing can be pushed before its contact network changes
/// (the paper's Sec. III A and Fig. 3): the contacts of two states compared (made and broken,
/// grain-grain and grain-wall), the compression test (the smallest pressure increment dp_b over
/// log-spaced increments, each from the original state) and the shear test (the smallest simple
/// shear dgamma_b, bracketed by doubling and bisected to a stated relative precision). Every
/// strained or compressed state is relaxed to the force tolerance before its contacts are read.
///
/// A pair is a contact when its overlap delta = 1 - r / sigma exceeds a threshold (default 1e-12).
/// Overlaps are computed from coordinates of size ~1 to round-off ~1e-16, and a contact of a
/// packing relaxed to max force 1e-14 carries a force ~delta (harmonic), so a threshold between
/// ~1e-14 and the overlaps of the packing (~p: 1e-7 at the paper's p_t) separates the contacts
/// from the near misses; docs/PHYSICS.md (section 4.5) shows that dp_b and dgamma_b do not move
/// when it changes by decades.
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
    /// The relaxation of every state (damped Newton to max force 1e-14), and how close a
    /// compression comes to p_0 + dp: within pressure_tolerance * dp.
    minimize::choice<T> relax{.which = minimize::method::newton};
    T pressure_tolerance = T(1e-3);
};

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

/// The compression test of scene s at its relaxed state x (docs/PHYSICS.md, section 4.5).
template <class Scene>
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
    jamming_params<T> jp;
    jp.protocol = jamming_protocol::fast;
    jp.minimiser = prm.relax;
    for (int k = 0; k < prm.increments; ++k) {
        const T dp = prm.increments == 1
                         ? prm.dp_min
                         : prm.dp_min * pow(prm.dp_max / prm.dp_min, T(k) / T(prm.increments - 1));
        Scene sc = s;
        typename Scene::dof_vector y = x;
        jp.target_pressure = out.pressure + dp;
        jp.tolerance = prm.pressure_tolerance * dp / jp.target_pressure;
        // Approached from below in steps of dphi / phi = D dp: the bulk modulus of a harmonic
        // packing near jamming is O(0.1-1) in these units, so a step raises p by about B dp <= dp
        // and the target is bracketed after a few steps without overshooting it by much (the
        // protocol's default 1 % steps would take a packing at 1e-7 to ~1e-3 and back).
        jp.fast_growth = std::min(T(1e-2), T(D) * dp);
        const auto r = jam(sc, y, jp);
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
    /// gamma reaches ~p / |dp/dgamma|: its contacts then break together and this is ~0.
    T pressure_b = 0;
    contact_changes<D> changes; ///< at gamma_b
    long relaxations = 0, iterations = 0;
    std::string diagnosis; ///< why not ok
};

/// The shear test of scene s at its relaxed state x: x -> F x with F = I + Gamma_m^T (gamma),
/// the simple shear of Voigt component m (elementary_strain), then relaxed (docs/PHYSICS.md,
/// section 4.5). The contacts may change and change back as gamma grows; the bisection finds a
/// change inside the first bracket [gamma / 2, gamma] of the doubling where they differ.
template <class Scene>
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
    Scene s0 = s;
    const auto before = contact_keys(s0.contacts(x), prm.threshold);
    // The contact changes and the pressure after the shear gamma, relaxed; false on failure.
    auto changes_at = [&](T gamma, contact_changes<D>& ch, T& pressure) {
        Scene sc = s;
        typename Scene::dof_vector y = x;
        sc.deform(y,
                  mat<D, T>(mat<D, T>::Identity() + elementary_strain<D, T>(m, gamma).transpose()));
        const auto r = minimize::run(sc, y, prm.relax);
        ++out.relaxations;
        out.iterations += r.iterations;
        if (!r.converged()) {
            out.ok = false;
            out.diagnosis = "relaxation at gamma = " + std::to_string(double(gamma)) +
                            " did not converge: " + r.diagnosis;
            return false;
        }
        ch = compare_contacts<D>(before, contact_keys(sc.contacts(y), prm.threshold));
        pressure = sc.pressure(y);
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
        }
    }
    return out;
}

} // namespace granvox
