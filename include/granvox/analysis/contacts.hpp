/// @file contacts.hpp  Contact network of a packing: contacts per grain (grain-grain and
/// grain-wall), rattlers (removed iteratively while they have fewer than D + 1 contacts) and the
/// isostatic count of the boundary.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granvox/energy/contact.hpp"

namespace granvox {

/// The contact network with rattlers removed.
template <int D, class T>
struct contact_network {
    std::vector<contact<D, T>> contacts; ///< every overlapping pair (rattlers included)
    std::vector<int> count;              ///< contacts per grain among non-rattlers
    std::vector<bool> rattler;           ///< grain removed as a rattler
    long n_rattlers = 0;
    long n_contacts = 0;      ///< contacts of non-rattlers (grain-grain and grain-wall)
    long n_wall_contacts = 0; ///< of which with a wall face
    /// Zero modes of the grains alone: D translations in a periodic cell, none inside walls,
    /// D (D + 1) / 2 rigid motions of a body that nothing holds (basic_scene::rigid_modes).
    int zero_modes = D;

    /// Non-rattler grains N'.
    long n_active() const { return long(rattler.size()) - n_rattlers; }
    /// Isostatic contact number at jamming onset, N_c = D N' - zero_modes + 1: one contact per
    /// degree of freedom of the non-rattlers beyond the global zero modes, plus one (a jammed
    /// packing carries a state of self-stress). Periodic: D(N' - 1) + 1 (Goodrich et al., PRE 90,
    /// 022138, 2014); fixed walls: D N' + 1. 0 when every grain is a rattler.
    long isostatic_count() const { return n_active() > 0 ? D * n_active() - zero_modes + 1 : 0; }
    /// Excess contacts N_c - N_c^iso.
    long excess() const { return n_contacts - isostatic_count(); }
};

/// Analyses the contacts of `n` grains: a grain with fewer than D + 1 contacts is a rattler;
/// its contacts are removed and the test repeats until no grain changes. A contact of a grain
/// with its own image counts for that grain twice; a wall contact (j = -1) counts for its grain.
/// zero_modes: D for a periodic cell, 0 inside walls (contact_network::isostatic_count); a
/// scene's are its rigid_modes.
template <int D, class T>
contact_network<D, T> analyse_contacts(std::vector<contact<D, T>> contacts, int n,
                                       int zero_modes = D) {
    contact_network<D, T> net;
    net.zero_modes = zero_modes;
    net.contacts = std::move(contacts);
    net.rattler.assign(std::size_t(n), false);
    std::vector<bool> alive(net.contacts.size(), true);
    bool changed = true;
    while (changed) {
        changed = false;
        net.count.assign(std::size_t(n), 0);
        for (std::size_t k = 0; k < net.contacts.size(); ++k)
            if (alive[k]) {
                ++net.count[std::size_t(net.contacts[k].i)];
                if (net.contacts[k].j >= 0)
                    ++net.count[std::size_t(net.contacts[k].j)];
            }
        for (int g = 0; g < n; ++g)
            if (!net.rattler[std::size_t(g)] && net.count[std::size_t(g)] < D + 1) {
                net.rattler[std::size_t(g)] = true;
                changed = true;
            }
        for (std::size_t k = 0; k < net.contacts.size(); ++k)
            if (alive[k] &&
                (net.rattler[std::size_t(net.contacts[k].i)] ||
                 (net.contacts[k].j >= 0 && net.rattler[std::size_t(net.contacts[k].j)]))) {
                alive[k] = false;
                changed = true;
            }
    }
    net.n_rattlers = 0;
    for (const bool r : net.rattler)
        net.n_rattlers += r;
    net.n_contacts = 0;
    for (std::size_t k = 0; k < alive.size(); ++k) {
        net.n_contacts += alive[k];
        net.n_wall_contacts += alive[k] && net.contacts[k].wall();
    }
    return net;
}

/// A fingerprint of a contact list: FNV-1a over the sorted (i, j, face, image) of every contact,
/// so that two states have the same fingerprint when (and, up to 64-bit collisions, only when)
/// the same pairs and grain-wall contacts overlap.
template <int D, class T>
std::uint64_t network_fingerprint(const std::vector<contact<D, T>>& contacts) {
    std::vector<std::array<int, 3 + D>> keys;
    keys.reserve(contacts.size());
    for (const auto& c : contacts) {
        std::array<int, 3 + D> k{c.i, c.j, c.face};
        for (int a = 0; a < D; ++a)
            k[std::size_t(3 + a)] = c.image[a];
        keys.push_back(k);
    }
    std::sort(keys.begin(), keys.end());
    std::uint64_t h = 14695981039346656037ull;
    for (const auto& k : keys)
        for (const int v : k) {
            auto u = static_cast<std::uint32_t>(v);
            for (int b = 0; b < 4; ++b, u >>= 8) {
                h ^= (u & 0xffu);
                h *= 1099511628211ull;
            }
        }
    return h;
}

/// The contact network of scene s in state x, with the zero modes of its boundary.
template <class Scene, class State>
contact_network<Scene::dim, typename Scene::scalar> contact_network_of(Scene& s, const State& x) {
    return analyse_contacts<Scene::dim, typename Scene::scalar>(s.contacts(x), int(s.size()),
                                                                Scene::rigid_modes);
}

} // namespace granvox
