/// @file enthalpy.hpp  The enthalpy H = U + p_t V of a periodic packing as an objective over the
/// grains and the scale of the cell (its shape held): one minimisation brings a packing to the
/// target pressure p_t, where pressure control by steps of the packing fraction needs one
/// minimisation per step (packing/jamming.hpp, the paper and fast protocols).
///
/// State y = (u, q): the grain coordinates u in the frame of an anchor cell H0, then
/// q = s ln(lambda). The packing it stands for has the cell lambda H0 and the positions lambda u,
/// so a change of q is an affine dilation of cell and grains together (the grains' relative
/// positions are the u). With x = lambda u and g = dU/dx:
///
///     dH/du = lambda g,     dH/dq = (dU/d ln lambda + D p_t V) / s = D V (p_t - p) / s,
///
/// dU/d ln lambda = tr(dU/dF) = -D V p (basic_scene::energy_gradient_dilation: for the pair term
/// in the pass over the pairs that gives g). At a minimum the grains are at force balance and p =
/// p_t. The length s (cell_scale) sets how stiff the cell's degree of freedom is for the minimiser:
/// s = c L sqrt(N), L = V^(1/D), c = 1 by default (not tuned).
///
/// The minimiser's force test reads lambda g, not g. relax_enthalpy() therefore re-anchors
/// (H0 <- lambda H0, u <- x, q <- 0) after each converged minimisation and repeats until one
/// converges without a step: there lambda = exp(0) = 1 exactly, so every |g_i| and
/// D V |p_t - p| / s are at most the tolerance in the packing's own units.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "granvox/core/dimension.hpp"
#include "granvox/minimize/objective.hpp"

namespace granvox {

/// Whether a scene can serve enthalpy_objective: a cell whose scale can be set, without
/// vertices (basic_scene::energy_gradient_dilation): a periodic packing, a spring network.
template <class Scene>
concept dilatable_scene = requires(Scene& s, const typename Scene::dof_vector& x,
                                   typename Scene::dof_vector& g, typename Scene::scalar& w) {
    { s.energy_gradient_dilation(x, g, w) } -> std::convertible_to<typename Scene::scalar>;
    s.set_cell(s.boundary().cell());
};

/// H = U + p_t V over y = (u, q) (see the file comment). Satisfies minimize::objective. Changes
/// the scene's cell at every evaluation; apply() leaves the scene and x at a state y.
template <dilatable_scene Scene>
class enthalpy_objective {
  public:
    using scalar = typename Scene::scalar;
    using T = scalar;
    static constexpr int D = Scene::dim;
    using dof_vector = typename Scene::dof_vector;

    /// Anchored at the scene's present cell; s = cell_scale L sqrt(N).
    enthalpy_objective(Scene& scene, T target_pressure, T cell_scale = T(1))
        : scene_(scene), h0_(scene.boundary().cell()), v0_(scene.volume()), pt_(target_pressure) {
        using std::pow, std::sqrt;
        if (!(target_pressure > T(0)) || !(cell_scale > T(0)))
            throw std::invalid_argument("enthalpy: the target pressure and the cell scale must be "
                                        "positive");
        s_ = cell_scale * pow(v0_, T(1) / T(D)) * sqrt(T(scene.size()));
    }

    Eigen::Index dof() const { return scene_.dof() + 1; }

    /// The state of positions x in the anchor cell (q = 0).
    dof_vector state(const dof_vector& x) const {
        dof_vector y(dof());
        y.head(scene_.dof()) = x;
        y[scene_.dof()] = T(0);
        return y;
    }

    /// lambda of state y: exp(q / s).
    T scale(const dof_vector& y) const {
        using std::exp;
        return exp(y[scene_.dof()] / s_);
    }

    /// The length s of q = s ln(lambda).
    T cell_length() const { return s_; }

    /// Sets the scene's cell to lambda H0 and x to lambda u.
    void apply(const dof_vector& y, dof_vector& x) {
        const T l = scale(y);
        scene_.set_cell(mat<D, T>(l * h0_));
        x = l * y.head(scene_.dof());
    }

    /// H(y); writes dH/dy into g.
    T energy_gradient(const dof_vector& y, dof_vector& g) {
        using std::pow;
        const Eigen::Index n = scene_.dof();
        const T l = scale(y);
        scene_.set_cell(mat<D, T>(l * h0_));
        x_ = l * y.head(n);
        T dilation = 0;
        const T u = scene_.energy_gradient_dilation(x_, gx_, dilation);
        const T v = pow(l, T(D)) * v0_;
        g.resize(n + 1);
        g.head(n) = l * gx_;
        g[n] = (dilation + T(D) * pt_ * v) / s_;
        return u + pt_ * v;
    }

  private:
    Scene& scene_;
    mat<D, T> h0_;
    T v0_, pt_, s_ = 1;
    dof_vector x_, gx_;
};

/// Minimises H = U + p_t V from positions x in the scene's cell with minimize(objective, y)
/// (minimize::relaxer), re-anchoring until a minimisation converges at its anchor (file
/// comment); at most max_anchors minimisations. Leaves the scene's cell and x at the result.
/// The result's energy is U, its max_force max_i |dU/dx_i|; iterations and evaluations are
/// summed, longest_stagnation the largest.
template <dilatable_scene Scene, class Minimize>
minimize::result<typename Scene::scalar>
relax_enthalpy(Scene& scene, typename Scene::dof_vector& x, typename Scene::scalar target_pressure,
               Minimize&& minimize, typename Scene::scalar cell_scale = 1, int max_anchors = 8) {
    using T = typename Scene::scalar;
    minimize::result<T> total;
    for (int k = 0; k < max_anchors; ++k) {
        enthalpy_objective<Scene> h(scene, target_pressure, cell_scale);
        auto y = h.state(x);
        minimize::result<T> r = minimize(h, y);
        h.apply(y, x);
        total.stat = r.stat;
        total.iterations += r.iterations;
        total.evaluations += r.evaluations;
        total.longest_stagnation = std::max(total.longest_stagnation, r.longest_stagnation);
        total.diagnosis = std::move(r.diagnosis);
        if (!r.converged() || r.iterations == 0)
            break;
        if (k + 1 == max_anchors) {
            total.stat = minimize::status::stalled;
            total.diagnosis = "the enthalpy minimisation moved in each of " +
                              std::to_string(max_anchors) + " re-anchored runs";
        }
    }
    typename Scene::dof_vector g;
    total.energy = scene.energy_gradient(x, g);
    total.max_force = g.size() ? g.template lpNorm<Eigen::Infinity>() : T(0);
    return total;
}

} // namespace granvox
