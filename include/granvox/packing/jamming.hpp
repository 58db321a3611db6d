/// @file jamming.hpp  Jamming protocols: random placement, growth by small packing-fraction
/// steps with a full minimisation after each, then grow/shrink until |p - p_t| / p_t < tol
/// (paper Sec. II A); a faster protocol that reaches the same states with fewer steps; and a
/// quench followed by one minimisation of the enthalpy U + p_t V (packing/enthalpy.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "granvox/core/enum_names.hpp"
#if defined(GRANVOX_COMPILED_INSTANCES)
// The compiled-instances mode only: the scenes whose instances are declared at the end (the top
// floor, granvox/instances.hpp); a program of the headers alone does not see the walls.
#include "granvox/instances.hpp"
#endif
#include "granvox/minimize/choice.hpp"
#include "granvox/packing/enthalpy.hpp"
#include "granvox/scene/periodic_scene.hpp"

namespace granvox {

/// Which jamming protocol.
enum class jamming_protocol {
    /// The paper's: start at phi < 0.01, grow by dphi/phi = 1e-3, minimise after every step,
    /// then grow/shrink with the step halved at every crossing of p_t.
    paper,
    /// Start at phi_start, grow by dphi/phi = 1e-2 until p > p_t brackets the target, then
    /// regula falsi (Illinois variant) on q = p^(1/(alpha-1)), which is nearly linear in phi
    /// above jamming (p ~ (phi - phi_J)^(alpha - 1)), with bisection whenever the interpolated
    /// point leaves the bracket.
    fast,
    /// Place at random at phi_quench (above jamming), minimise U there (a quench), then minimise
    /// the enthalpy U + p V over the grains and the cell's scale, shape held
    /// (packing/enthalpy.hpp), at p = max(p_t, enthalpy_min_pressure): two minimisations (and
    /// re-anchoring); below enthalpy_min_pressure the fast protocol's regula falsi finishes.
    /// Periodic cells only.
    enthalpy,
};

inline constexpr enum_names<jamming_protocol, 3> jamming_protocol_names{
    "protocol",
    {{{jamming_protocol::paper, "paper"},
      {jamming_protocol::fast, "fast"},
      {jamming_protocol::enthalpy, "enthalpy"}}}};

inline std::string_view to_string(jamming_protocol p) {
    return jamming_protocol_names.name(p);
}

/// Parses "paper", "fast" or "enthalpy"; throws std::invalid_argument otherwise.
inline jamming_protocol parse_jamming_protocol(std::string_view s) {
    return jamming_protocol_names.parse(s);
}

template <class T>
struct jamming_result;

/// Parameters of the jamming protocols.
template <class T>
struct jamming_params {
    T target_pressure = T(1e-7); ///< p_t
    T tolerance = T(1e-3);       ///< stop when |p - p_t| / p_t < tolerance
    T growth = T(1e-3);          ///< dphi / phi of the growth steps (paper protocol)
    T fast_growth = T(1e-2);     ///< dphi / phi of the growth steps (fast protocol)
    T phi_start = T(0.005);      ///< initial packing fraction of the paper protocol (< 0.01)
    /// Initial packing fraction of the fast protocol, below jamming (phi_J ~ 0.84 in 2D, 0.64
    /// in 3D for this bidisperse mixture).
    T fast_phi_start_2d = T(0.005), fast_phi_start_3d = T(0.005);
    long max_steps = 200000; ///< cap on protocol steps (minimisations)
    /// Packing fraction of the enthalpy protocol's quench, above jamming (phi_J ~ 0.84 in 2D,
    /// 0.64 in 3D): the random placement is dilated to it first. Not tuned.
    T quench_phi_2d = T(0.86), quench_phi_3d = T(0.66);
    /// c in the length s = c L sqrt(N) of the cell's degree of freedom (packing/enthalpy.hpp).
    T cell_scale = T(1);
    /// The enthalpy protocol minimises H at max(p_t, this) and continues below it with the fast
    /// protocol's regula falsi at fixed cell from that jammed state: near jamming H's landscape
    /// is nearly flat and its minimisation creeps through rearrangements (docs/BENCHMARKS.md
    /// "Enthalpy route": 3D N = 1024 at p_t = 1e-7 took 1.5e6 FIRE steps).
    T enthalpy_min_pressure = T(1e-4);
    /// The enthalpy protocol places at phi_quench and minimises there first; false: it starts
    /// from the given state (a jammed packing taken to another pressure: a sweep).
    bool enthalpy_quench = true;
    /// Relax the images nearest the origin (scene::centre) from the start: the force criterion
    /// 1e-14 stays reachable in large boxes. Off where the caller compares contacts by their
    /// image shifts across calls (packing/rearrangements.hpp: a grain moved to another image
    /// would change its contacts' keys).
    bool centre = true;
    jamming_protocol protocol = jamming_protocol::paper;
    minimize::choice<T> minimiser; ///< the relaxation after every step (overload of jam below)

    /// The dilute gas the fast (and enthalpy) protocol's placements start from in dimension D.
    T fast_start_fraction(int D) const { return D == 2 ? fast_phi_start_2d : fast_phi_start_3d; }
    /// The packing fraction a jamming by `protocol` starts from in dimension D: phi_start for the
    /// paper's protocol, fast_start_fraction(D) for the others.
    T start_fraction(int D) const {
        return protocol == jamming_protocol::paper ? phi_start : fast_start_fraction(D);
    }
    /// Called after every minimisation with the result so far (steps, iterations, phi and
    /// pressure of the state just relaxed): progress reports. Empty: none.
    std::function<void(const jamming_result<T>&)> observer;
};

/// Outcome of a jamming run.
template <class T>
struct jamming_result {
    bool converged = false;
    T phi = 0, pressure = 0, energy = 0, max_force = 0;
    long steps = 0;                ///< minimisations performed
    long minimizer_iterations = 0; ///< summed over all minimisations
    /// The longest run without progress in any minimisation (the stall test's measure,
    /// minimize::result::longest_stagnation).
    long longest_stagnation = 0;
    /// How the last minimisation ended: converged, or why the protocol stopped (stalled:
    /// the minimiser's stall test or another stop for lack of progress).
    minimize::status minimizer_status = minimize::status::converged;
    /// 0 when every minimisation met the minimiser's force_tol; otherwise the force criterion
    /// the minimisations met instead, after one stalled within the round-off floor
    /// (roundoff_force; jam with prm.minimiser only).
    T force_floor = 0;
    std::string diagnosis; ///< why it stopped, when not converged
};

/// Bidisperse radii: N/2 small (diameter 1) and N/2 large (diameter 1.4), small first.
template <class T>
Eigen::Matrix<T, Eigen::Dynamic, 1> bidisperse_radii(int n, T ratio = T(1.4)) {
    if (n < 2 || n % 2)
        throw std::invalid_argument("bidisperse packings need an even N >= 2, got " +
                                    std::to_string(n));
    Eigen::Matrix<T, Eigen::Dynamic, 1> r(n);
    for (int k = 0; k < n; ++k)
        r[k] = k < n / 2 ? T(0.5) : T(0.5) * ratio;
    return r;
}

/// Uniform random positions H s, s uniform in [0, 1)^D: in a periodic cell or a voxel with edge
/// matrix H (deterministic for a seed: mt19937_64 and the canonical 53-bit conversion, which the
/// C++ standard fixes).
template <int D, class T>
Eigen::Matrix<T, Eigen::Dynamic, 1> random_positions(const mat<D, T>& cell, int n,
                                                     std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    Eigen::Matrix<T, Eigen::Dynamic, 1> x(D * n);
    for (int k = 0; k < n; ++k) {
        vec<D, T> s;
        for (int a = 0; a < D; ++a)
            s[a] = T(std::generate_canonical<double, 53>(rng));
        x.template segment<D>(D * k) = cell * s;
    }
    return x;
}

template <int D, class T>
Eigen::Matrix<T, Eigen::Dynamic, 1> random_positions(const periodic<D, T>& box, int n,
                                                     std::uint64_t seed) {
    return random_positions<D, T>(box.cell(), n, seed);
}

/// The cell of shape `shape` (any scale) scaled so that `radius` fills packing fraction phi.
template <int D, class T>
mat<D, T> cell_for_fraction(const Eigen::Matrix<T, Eigen::Dynamic, 1>& radius, T phi,
                            const mat<D, T>& shape) {
    T v = 0;
    for (Eigen::Index k = 0; k < radius.size(); ++k)
        v += ball_volume<D, T>(radius[k]);
    using std::pow;
    return mat<D, T>(pow(v / (phi * shape.determinant()), T(1) / T(D)) * shape);
}

/// A cubic (square) periodic cell in which `radius` fills packing fraction phi.
template <int D, class T>
periodic<D, T> cube_for_fraction(const Eigen::Matrix<T, Eigen::Dynamic, 1>& radius, T phi) {
    return periodic<D, T>(cell_for_fraction<D, T>(radius, phi, mat<D, T>::Identity()));
}

/// dp/d ln phi under an affine compression of `scene` at x (fractional positions held, no
/// relaxation): with s = ln lambda for x -> lambda x, U_s = tr(dU/dF) = -D V p and
/// U_ss = tr(dU/dF) + sum_ab d2U/dF_aa dF_bb, so dp/ds = -sum_ab d2U/dF_aa dF_bb / (D V) - (D - 1)
/// p and d ln phi = -D ds. For pair forces the double sum is sum_pairs k r^2 (the affine bulk
/// modulus at p = 0). Relaxation only softens: the measured slope (the bulk modulus B = dp/d ln
/// phi) is at most this.
template <class Scene>
typename Scene::scalar affine_pressure_slope(Scene& scene, const typename Scene::dof_vector& x) {
    using T = typename Scene::scalar;
    constexpr int D = Scene::dim;
    const auto h = scene.strain_hessian(x);
    T sum = 0;
    for (int a = 0; a < D; ++a)
        for (int b = 0; b < D; ++b)
            sum += h(a * D + a, b * D + b);
    return sum / (T(D * D) * scene.volume(x)) + T(D - 1) * scene.pressure(x) / T(D);
}

/// The max force that rounding the coordinates of x to doubles can leave (linearised):
/// ||d2U/dx dx||_inf ulp(max_i |x_i|), a force change of the Hessian's largest absolute row sum
/// for a shift of one unit in the last place of the largest coordinate in every coordinate.
/// Rounding to the nearest double is half that; the other half is the margin for the rounding of
/// the minimiser's updates. A force criterion below it need not be reachable by any state of
/// doubles: in 2D cells of 4096 grains (|x| up to 37, spacing 7.1e-15) FIRE stalls at 1e-14
/// (docs/BENCHMARKS.md "Jamming at scale").
template <class Scene>
typename Scene::scalar roundoff_force(Scene& scene, const typename Scene::dof_vector& x) {
    using T = typename Scene::scalar;
    using std::abs, std::nextafter;
    if (x.size() == 0)
        return T(0);
    const Eigen::SparseMatrix<T> h = scene.hessian(x);
    T norm = 0; // the largest absolute row sum, from the columns (h is symmetric)
    for (Eigen::Index k = 0; k < h.outerSize(); ++k) {
        T sum = 0;
        for (typename Eigen::SparseMatrix<T>::InnerIterator it(h, k); it; ++it)
            sum += abs(it.value());
        norm = std::max(norm, sum);
    }
    const T m = x.cwiseAbs().maxCoeff();
    return norm * (nextafter(m, std::numeric_limits<T>::infinity()) - m);
}

namespace detail {
/// Whether jam() can run the enthalpy protocol on Scene with minimiser callable Minimize: a scene
/// enthalpy_objective accepts, and a callable on that objective (minimize::relaxer).
template <class Scene, class Minimize>
constexpr bool minimises_enthalpy() {
    if constexpr (dilatable_scene<Scene>)
        return std::is_invocable_v<Minimize&, enthalpy_objective<Scene>&,
                                   typename Scene::dof_vector&>;
    else
        return false;
}
} // namespace detail

/// Drives `scene` (positions x) to the target pressure with the cell shape fixed (growth is an
/// affine compression of cell and positions, so lengths stay in units of sigma_s), calling
/// minimize(scene, x) -> minimize::result after every change of the packing fraction.
template <class Scene, class Minimize>
jamming_result<typename Scene::scalar> jam(Scene& scene, typename Scene::dof_vector& x,
                                           const jamming_params<typename Scene::scalar>& prm,
                                           Minimize&& minimize) {
    using T = typename Scene::scalar;
    using std::abs, std::pow;
    constexpr int D = Scene::dim;
    jamming_result<T> out;
    const T pt = prm.target_pressure;
    if (!(pt > T(0)))
        throw std::invalid_argument("target pressure must be positive");
    const T alpha = T(scene.pair().potential().exponent());
    // In a periodic cell, relax the images nearest the origin (scene::centre): with |x| at most
    // half the box the spacing of doubles is half or less of that at the far corner, so the
    // force criterion 1e-14 stays reachable in large boxes. The compressions below scale about
    // the origin and keep the grains centred.
    if (prm.centre)
        scene.centre(x);
    // Books one minimisation's result; false (with the diagnosis) unless it converged.
    auto take = [&](const minimize::result<T>& r, const std::string& what) -> bool {
        ++out.steps;
        out.minimizer_iterations += r.iterations;
        out.longest_stagnation = std::max(out.longest_stagnation, r.longest_stagnation);
        out.energy = r.energy;
        out.max_force = r.max_force;
        out.minimizer_status = r.stat;
        if (r.stat != minimize::status::converged) {
            out.diagnosis =
                what + " " + std::string(minimize::to_string(r.stat)) + ": " + r.diagnosis;
            return false;
        }
        out.pressure = scene.pressure(x);
        out.phi = scene.packing_fraction(x);
        if (prm.observer)
            prm.observer(out);
        return true;
    };
    auto relax = [&]() -> bool {
        return take(minimize(scene, x), "minimisation " + std::to_string(out.steps + 1));
    };
    // Growing the grains by f in a fixed cell is, up to the unit of length, the affine
    // compression of cell and positions by 1/f. granvox compresses, so that lengths stay in units
    // of the small diameter and pressures and forces in eps/sigma_s^D and eps/sigma_s: the target
    // pressure and the force tolerance keep their meaning (docs/PHYSICS.md section 1).
    auto to_fraction = [&](T phi_new) { scene.dilate(x, pow(out.phi / phi_new, T(1) / T(D))); };
    auto grow = [&](T dphi_over_phi) { to_fraction(out.phi * (T(1) + dphi_over_phi)); };
    auto done = [&] { return abs(out.pressure - pt) / pt < prm.tolerance; };

    if (prm.protocol == jamming_protocol::enthalpy) {
        // The quench at fixed cell, then H = U + p_t V with the cell's scale free. The enthalpy
        // minimisation needs a minimiser callable on any objective (minimize::relaxer) and a
        // cell whose scale it can set (dilatable_scene: a periodic cell).
        if constexpr (detail::minimises_enthalpy<Scene, Minimize>()) {
            if (prm.enthalpy_quench) {
                out.phi = scene.packing_fraction(x);
                to_fraction(D == 2 ? prm.quench_phi_2d : prm.quench_phi_3d);
                if (!relax())
                    return out;
            }
            const T pe = std::max(pt, prm.enthalpy_min_pressure);
            if (!take(relax_enthalpy(scene, x, pe, minimize, prm.cell_scale),
                      "the enthalpy minimisation"))
                return out;
            if (pe > pt) { // below the enthalpy route's range: regula falsi at fixed cell
                jamming_params<T> rest = prm;
                rest.protocol = jamming_protocol::fast;
                rest.centre = false;
                rest.max_steps = prm.max_steps - out.steps;
                const long steps = out.steps;
                const long iterations = out.minimizer_iterations;
                if (prm.observer) // counts continued from the enthalpy minimisation
                    rest.observer = [&](const jamming_result<T>& r) {
                        auto all = r;
                        all.steps += steps;
                        all.minimizer_iterations += iterations;
                        prm.observer(all);
                    };
                const auto f = jam(scene, x, rest, minimize);
                const long stagnation = out.longest_stagnation;
                out = f;
                out.steps += steps;
                out.minimizer_iterations += iterations;
                out.longest_stagnation = std::max(out.longest_stagnation, stagnation);
                return out;
            }
            out.converged = done();
            if (!out.converged)
                out.diagnosis =
                    "the enthalpy minimum has p = " + std::to_string(double(out.pressure)) +
                    ", not p_t";
            return out;
        } else {
            throw std::invalid_argument(
                "the enthalpy protocol needs a periodic cell and a minimiser for any objective "
                "(minimize::relaxer); use the fast or the paper protocol");
        }
    } else if (prm.protocol == jamming_protocol::paper) {
        T step = prm.growth;
        int last_side = 0; // -1 below p_t, +1 above
        while (out.steps < prm.max_steps) {
            if (!relax())
                return out;
            if (done()) {
                out.converged = true;
                return out;
            }
            const int side = out.pressure > pt ? 1 : -1;
            if (last_side != 0 && side != last_side)
                step /= T(2);
            if (step < T(1e-12)) // collapsed onto a pressure jump (see the fast protocol)
                step = prm.growth / T(10);
            last_side = side;
            if (side < 0)
                grow(step);
            else
                to_fraction(out.phi / (T(1) + step));
        }
    } else {
        // Growth until p > p_t, then regula falsi (Illinois variant) on the bracket [lo, hi]
        // of q(phi) = p^(1/(alpha-1)) - p_t^(1/(alpha-1)), q(lo) < 0 < q(hi). From a jammed
        // state the next packing fraction is a Newton step on q in ln phi instead, wherever it
        // stays inside the bracket and the growth step: the slope is the secant through this and
        // the latest jammed state before it, or the affine slope (affine_pressure_slope) until
        // there is one. From an unjammed state the regula falsi or bisection steps (the secant
        // through the jammed states has just been tried there).
        // The affine slope bounds the relaxed one from above, so the first step falls short of
        // p_t and the secant then lands close to it: a packing taken to a nearby pressure (a
        // sweep) is compressed quasi-statically in two or three minimisations, instead of a
        // growth step that overshoots to p ~ 1e-3 and may rearrange it.
        const T e = T(1) / (alpha - T(1));
        const T qt = pow(pt, e);
        T lo = 0, hi = 0, qlo = 0, qhi = 0;
        bool bracketed = false;
        int last_end = 0; // which end moved last: -1 lo, +1 hi (Illinois halving)
        T growth = prm.fast_growth;
        // The latest jammed state before this one: ln phi and q.
        T jam_lphi = 0, jam_q = 0;
        bool jammed_before = false;
        while (out.steps < prm.max_steps) {
            if (!relax())
                return out;
            if (done()) {
                out.converged = true;
                return out;
            }
            const T q = pow(out.pressure, e) - qt;
            T next;
            if (!bracketed) {
                if (q < 0) {
                    lo = out.phi;
                    qlo = q;
                } else {
                    hi = out.phi;
                    qhi = q;
                }
                bracketed = lo > 0 && hi > 0;
                if (bracketed)
                    next = hi - qhi * (hi - lo) / (qhi - qlo);
                else if (q < 0)
                    next = out.phi * (T(1) + growth);
                else
                    next = out.phi / (T(1) + growth);
            } else {
                if (q < 0) {
                    lo = out.phi;
                    qlo = q;
                    if (last_end < 0)
                        qhi /= T(2);
                    last_end = -1;
                } else {
                    hi = out.phi;
                    qhi = q;
                    if (last_end > 0)
                        qlo /= T(2);
                    last_end = 1;
                }
                next = hi - qhi * (hi - lo) / (qhi - qlo);
            }
            // Jammed: a pressure on the scale of p_t. Below jamming the relaxed state keeps
            // overlaps of the force tolerance's size, a pressure of ~1e-14 off any branch.
            if (out.pressure > T(1e-3) * pt) {
                using std::exp, std::log;
                const T lphi = log(out.phi);
                T slope = 0; // dq / d ln phi
                if (jammed_before && lphi != jam_lphi)
                    slope = (q - jam_q) / (lphi - jam_lphi);
                if (!(slope > 0)) // a rearrangement between them, or the first jammed state
                    slope = e * pow(out.pressure, e - T(1)) * affine_pressure_slope(scene, x);
                jam_lphi = lphi;
                jam_q = q;
                jammed_before = true;
                if (slope > 0) {
                    const T newton = out.phi * exp(-q / slope);
                    if (newton < out.phi * (T(1) + growth) && newton > out.phi / (T(1) + growth) &&
                        (!bracketed || (newton > lo && newton < hi)))
                        next = newton;
                }
            }
            if (bracketed && !(next > lo && next < hi))
                next = T(0.5) * (lo + hi);
            // A rearrangement can make p jump across p_t: the bracket then collapses onto the
            // jump without ever meeting the tolerance. Restart the search from the current
            // state with small steps, on whatever branch the packing is now.
            if (bracketed && hi - lo < T(1e-9) * out.phi) {
                bracketed = false;
                lo = hi = qlo = qhi = 0;
                last_end = 0;
                jammed_before = false;
                growth = prm.fast_growth / T(100);
                next = q < 0 ? out.phi * (T(1) + growth) : out.phi / (T(1) + growth);
            }
            to_fraction(next);
        }
    }
    out.diagnosis = "no convergence to p_t within " + std::to_string(prm.max_steps) +
                    " minimisations (p = " + std::to_string(double(out.pressure)) + ")";
    return out;
}

/// The same, relaxing with the minimiser chosen in prm.minimiser. A minimisation of the scene
/// that stalls with its max force within roundoff_force() of force balance counts as converged,
/// and the later ones stop at twice the max force it reached, at most the floor
/// (jamming_result::force_floor): in large 2D cells the criterion 1e-14 lies below what double
/// coordinates resolve. Every other run takes the same steps as minimize::relaxer(prm.minimiser).
template <class Scene>
jamming_result<typename Scene::scalar> jam(Scene& scene, typename Scene::dof_vector& x,
                                           const jamming_params<typename Scene::scalar>& prm) {
    using T = typename Scene::scalar;
    minimize::choice<T> c = prm.minimiser;
    T floor = 0;
    auto relax = [&](auto& objective, auto& y) {
        auto r = minimize::run(objective, y, c);
        if constexpr (std::is_same_v<std::remove_cvref_t<decltype(objective)>, Scene>) {
            if (r.stat == minimize::status::stalled) {
                const T f = roundoff_force(objective, y);
                if (r.max_force <= f) {
                    r.stat = minimize::status::converged;
                    r.diagnosis.clear();
                    // Twice the max force this minimisation reached (what the rest can reach
                    // too), at most the floor: a later stall is accepted at the floor again.
                    c.force_tol = std::max(c.force_tol, std::min(f, 2 * r.max_force));
                    floor = c.force_tol;
                }
            }
        }
        return r;
    };
    auto out = jam(scene, x, prm, relax);
    out.force_floor = floor;
    return out;
}

} // namespace granvox

/// jam with the chosen minimiser for scene S (instances.hpp).
#define GRANVOX_JAMMING_INSTANCES(S)                                                               \
    GRANVOX_INSTANTIATE granvox::jamming_result<S::scalar> granvox::jam<S>(                        \
        S&, S::dof_vector&, const ::granvox::jamming_params<S::scalar>&);

#if defined(GRANVOX_COMPILED_INSTANCES) && !defined(GRANVOX_INSTANTIATE)
#define GRANVOX_INSTANTIATE extern template
GRANVOX_INSTANCE_SCENES(GRANVOX_JAMMING_INSTANCES)
#undef GRANVOX_INSTANTIATE
#endif
