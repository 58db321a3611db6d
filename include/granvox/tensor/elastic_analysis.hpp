/// @file elastic_analysis.hpp  What one elastic tensor means in the lab: its directional moduli
/// and their extremes, its wave speeds, its isotropic (Hill) estimates and its closest tensor of
/// each symmetry class, as one result with one field table (`granvox elastic-analysis`, Python
/// granvox.elastic_analysis; docs/ANISOTROPY.md).
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "granvox/core/fields.hpp"
#include "granvox/core/parameter_error.hpp"
#include "granvox/tensor/anisotropy.hpp"
#include "granvox/tensor/directional.hpp"
#include "granvox/tensor/symmetry_class.hpp"
#include "granvox/tensor/waves.hpp"

namespace granvox {

/// The settings of an analysis.
struct elastic_analysis_options {
    /// Mass density rho of the material the tensor describes (for a packing of grains of mass
    /// density rho_g at packing fraction phi: rho = rho_g phi). The wave speeds scale as
    /// rho^-1/2; nothing else depends on it.
    double density = 1;
    /// Relative distance |C - C_class| / |C| up to which a tensor counts as of a class. 1e-2
    /// recovers the declared class of 1060 of the 1181 DFT tensors of data/ (1e-3: 777; the DFT
    /// tensors carry errors of that order; docs/ANISOTROPY.md).
    double symmetry_tolerance = 1e-2;

    /// Throws parameter_error naming the field for a density or tolerance that is not a finite
    /// number > 0 (the one check of the CLI, the configuration and Python).
    void check() const {
        require_positive("density", density);
        require_positive("symmetry_tolerance", symmetry_tolerance);
    }
};

/// Isotropic estimates from the Voigt-Reuss-Hill averages: K_H = (K_V + K_R)/2, G_H likewise,
/// and the Young's modulus and Poisson's ratio of the isotropic solid with those moduli
/// (3D: E = 9KG/(3K+G), nu = (3K-2G)/(2(3K+G)); 2D: E = 4KG/(K+G), nu = (K-G)/(K+G)).
struct hill_estimates {
    double K, G, E, nu;
};

template <int D>
hill_estimates hill_of(const voigt_reuss<double>& vr) {
    hill_estimates h{};
    h.K = (vr.K_V + vr.K_R) / 2;
    h.G = (vr.G_V + vr.G_R) / 2;
    if constexpr (D == 3) {
        h.E = 9 * h.K * h.G / (3 * h.K + h.G);
        h.nu = (3 * h.K - 2 * h.G) / (2 * (3 * h.K + h.G));
    } else {
        h.E = 4 * h.K * h.G / (h.K + h.G);
        h.nu = (h.K - h.G) / (h.K + h.G);
    }
    return h;
}

/// The whole analysis of one tensor.
template <int D>
struct elastic_analysis {
    directional_extremes<D> directional;
    wave_extremes<D> waves;
    hill_estimates hill{};
    std::vector<closest_tensor<D>> closest; ///< in symmetry_classes<D>() order
    symmetry_class symmetry = symmetry_class::triclinic;
    double symmetry_tolerance = 0;
};

/// Analyses the symmetric part of C. Throws parameter_error for bad options and
/// std::invalid_argument for a non-finite or singular C.
template <int D>
elastic_analysis<D> analyse_elasticity(const voigt_matrix<D, double>& C_in,
                                       const elastic_analysis_options& o = {}) {
    o.check();
    const voigt_matrix<D, double> C = (C_in + C_in.transpose()) / 2;
    elastic_analysis<D> a;
    a.directional = directional_extremes_of<D>(C);
    a.waves = wave_extremes_of<D>(C, o.density);
    a.hill = hill_of<D>(voigt_reuss_averages<D, double>(C));
    a.closest = closest_symmetric_tensors<D>(C);
    a.symmetry = most_symmetric_class<D>(a.closest, o.symmetry_tolerance);
    a.symmetry_tolerance = o.symmetry_tolerance;
    return a;
}

/// The names of the wave modes of dimension D, fastest first.
template <int D>
const char* wave_mode_name(int k) {
    constexpr const char* names3[] = {"P", "S1", "S2"};
    constexpr const char* names2[] = {"P", "S"};
    return D == 3 ? names3[k] : names2[k];
}

/// The analysis's fields, each given to `w` (a field_writer) by name, in this order:
/// positive_definite; E, beta, G, nu each as _min, _max (and _ratio for E and G) with the
/// directions _min_n, _max_n (G and nu also _min_m, _max_m); K_Hill, G_Hill, E_Hill, nu_Hill;
/// density, waves_propagate, and per mode X (P, S1, S2; 2D P, S) v_X_min, v_X_max with
/// v_X_min_n, v_X_max_n and the wave moduli rho v^2 as M_X_min, M_X_max; symmetry_class,
/// symmetry_tolerance, and per class c distance_c, axes_c (3 x 3 or 2 x 2, columns the class's
/// axes) and closest_c (the Voigt matrix).
template <int D>
void visit_fields(const elastic_analysis<D>& a, field_writer& w) {
    const auto& d = a.directional;
    w.flag("positive_definite", d.positive_definite);
    auto range = [&](const std::string& name, const directional_range<D>& r, bool ratio,
                     bool with_m) {
        w.number((name + "_min").c_str(), r.min.value);
        w.number((name + "_max").c_str(), r.max.value);
        if (ratio)
            w.number((name + "_ratio").c_str(), r.ratio());
        w.vector((name + "_min_n").c_str(), r.min.n);
        w.vector((name + "_max_n").c_str(), r.max.n);
        if (with_m) {
            w.vector((name + "_min_m").c_str(), r.min.m);
            w.vector((name + "_max_m").c_str(), r.max.m);
        }
    };
    range("E", d.E, true, false);
    range("beta", d.beta, false, false);
    range("G", d.G, true, true);
    range("nu", d.nu, false, true);
    w.number("K_Hill", a.hill.K);
    w.number("G_Hill", a.hill.G);
    w.number("E_Hill", a.hill.E);
    w.number("nu_Hill", a.hill.nu);
    w.number("density", a.waves.density);
    bool propagate = true;
    for (int k = 0; k < D; ++k)
        propagate = propagate && a.waves.modulus[std::size_t(k)].min.value > 0;
    w.flag("waves_propagate", propagate);
    for (int k = 0; k < D; ++k) {
        const std::string x = wave_mode_name<D>(k);
        const auto& m = a.waves.modulus[std::size_t(k)];
        w.number(("v_" + x + "_min").c_str(), a.waves.speed[std::size_t(k)][0]);
        w.number(("v_" + x + "_max").c_str(), a.waves.speed[std::size_t(k)][1]);
        w.vector(("v_" + x + "_min_n").c_str(), m.min.n);
        w.vector(("v_" + x + "_max_n").c_str(), m.max.n);
        w.number(("M_" + x + "_min").c_str(), m.min.value);
        w.number(("M_" + x + "_max").c_str(), m.max.value);
    }
    w.text("symmetry_class", to_string(a.symmetry));
    w.number("symmetry_tolerance", a.symmetry_tolerance);
    for (const auto& c : a.closest) {
        const std::string name(to_string(c.id));
        w.number(("distance_" + name).c_str(), c.distance);
        w.matrix(("axes_" + name).c_str(), c.axes);
        w.matrix(("closest_" + name).c_str(), c.tensor);
    }
}

/// The fields (visit_fields) appended to `table`.
template <int D>
void append_fields(std::vector<field>& table, const elastic_analysis<D>& a) {
    field_writer w(table);
    visit_fields(a, w);
}

} // namespace granvox
