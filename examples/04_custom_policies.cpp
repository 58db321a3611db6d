// Example 4: a new pair potential and a new minimiser, plugged in as policies, with their checks.
//
// usage: 04_custom_policies [N=32] [PRESSURE=1e-3] [SEED=1]
//
// A scene is scene<Boundary, Potential>: the boundary (periodic cell, fixed or flexible walls)
// and the contact law are compile-time policies, and every algorithm (minimisers, jamming,
// linear response, finite strain) is written against the scene's interface only. So a new
// contact law is a small struct, and everything works for it in 2D and 3D at once. The same
// holds for minimisers: anything with a name, a parameter struct and a static minimize(p, x,
// params) can relax any scene, inside jam() and finite_strain() too.
//
// The potential: a purely repulsive Lennard-Jones contact (the Weeks-Chandler-Andersen form
// with its minimum moved to contact), in the overlap delta = 1 - r/sigma with s = 1/(1 - delta):
//
//   U(delta) = eps (s^12 - 2 s^6 + 1),   dU/ddelta = 12 eps (s^13 - s^7),
//   d2U/ddelta2 = 12 eps (13 s^14 - 7 s^8),
//
// zero with zero slope at contact (delta = 0) and harmonic there with stiffness 72 eps; it
// stiffens steeply with the overlap. With eps = 1/72 it matches the harmonic potential of the
// other examples near jamming.
//
// The minimiser: nonlinear conjugate gradients (Polak-Ribiere+, restarted along -g whenever the
// direction is not downhill) with a line search on the directional derivative alone. A line
// search that tests the energy (Armijo) cannot reach a max force of 1e-14: near the minimum a
// step lowers U by about a |g|^2 ~ 1e-28, far below the round-off of U itself (~1e-16 |U|). The
// derivative phi'(a) = g(x + a d).d is computed to full relative precision at any force, so a
// secant search for phi'(a) = 0 keeps working down to the tolerance.
//
// The checks, each against an independent route: the potential's derivatives against finite
// differences of its value; the scene's gradient and Hessian against finite differences of its
// energy and gradient; the minimiser on a quadratic with a known minimum; then a packing jammed
// with both, and its modulus tensor by linear response (analytic strain derivatives of the new
// potential) against finite strain (relaxations by the new minimiser).
//
// Output, for D = 2 and D = 3: one line "<D>D <quantity> <value>" per result.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <random>
#include <string>
#include <string_view>

#include <granvox/core/allocator.hpp>
#include <granvox/elastic/finite_strain.hpp>
#include <granvox/elastic/linear_response.hpp>
#include <granvox/minimize/fire.hpp>
#include <granvox/packing/jamming.hpp>

namespace {

using namespace granvox;

// ---- The potential: value, d1 = dU/ddelta, d2 = d2U/ddelta2 for delta > 0 (the pair term
// calls them for overlapping pairs only; U must vanish at delta = 0) and a name for outputs:
// what the concept granvox::pair_potential (potential/pair_potential.hpp) requires, checked by
// the static_assert below. The fast jamming protocol also asks for exponent(), the alpha of
// U ~ delta^alpha at small overlap (p ~ (phi - phi_J)^(alpha - 1) near jamming), which it
// interpolates with; for a law that is not a power law give its small-overlap exponent (here 2,
// harmonic at contact). A poor value slows the protocol's bracketing; the state it stops at
// meets the same pressure tolerance either way. Parameters are members (eps here): pass the
// object to the scene's constructor, scene_type(boundary, radius, potential).
struct repulsive_lj {
    double eps = 1.0 / 72.0;
    template <class T>
    T value(T d) const {
        const T s6 = pow6(T(1) / (T(1) - d));
        return T(eps) * (s6 * s6 - T(2) * s6 + T(1));
    }
    template <class T>
    T d1(T d) const {
        const T s = T(1) / (T(1) - d), s6 = pow6(s);
        return T(12) * T(eps) * s * s6 * (s6 - T(1));
    }
    template <class T>
    T d2(T d) const {
        const T s = T(1) / (T(1) - d), s6 = pow6(s);
        return T(12) * T(eps) * s * s * s6 * (T(13) * s6 - T(7));
    }
    static constexpr std::string_view name() { return "repulsive_lj"; }
    static constexpr double exponent() { return 2.0; }

  private:
    template <class T>
    static T pow6(T s) {
        const T s2 = s * s;
        return s2 * s2 * s2;
    }
};
static_assert(pair_potential<repulsive_lj> && pair_potential<repulsive_lj, long double>);

// ---- The minimiser policy: name, params<T>, minimize(p, x, params) -> minimize::result<T>.
// It sees only the objective concept: p.dof() and p.energy_gradient(x, g).
struct conjugate_gradient {
    static constexpr std::string_view name = "cg";
    template <class T>
    struct params {
        T force_tol = T(1e-14);          // converged when max_i |dU/dx_i| <= force_tol
        long max_iterations = 1'000'000; // cap on line searches
        T first_step = T(1e-2);          // trial step of the first line search
        int line_search_evaluations = 40;
    };

    template <minimize::objective P>
    static minimize::result<typename P::scalar>
    minimize(P& p, minimize::dof_vector<typename P::scalar>& x,
             const params<typename P::scalar>& prm) {
        using T = typename P::scalar;
        using vector = minimize::dof_vector<T>;
        using std::abs, std::isfinite, std::max;
        minimize::result<T> r;
        vector g(p.dof()), gt(p.dof()), d(p.dof()), xt(p.dof());
        r.energy = p.energy_gradient(x, g);
        r.evaluations = 1;
        d = -g;
        T step = prm.first_step;
        const auto stop = [&](minimize::status s, std::string why) {
            r.stat = s;
            r.max_force = g.cwiseAbs().maxCoeff();
            r.diagnosis = std::move(why);
            return r;
        };
        for (r.iterations = 0;; ++r.iterations) {
            const T fmax = g.cwiseAbs().maxCoeff();
            if (!isfinite(r.energy) || !isfinite(fmax))
                return stop(minimize::status::non_finite, "non-finite energy or gradient");
            if (fmax <= prm.force_tol)
                return stop(minimize::status::converged, "");
            if (r.iterations == prm.max_iterations)
                return stop(minimize::status::max_iterations, "iteration cap reached");
            T slope0 = g.dot(d);
            if (!(slope0 < 0)) { // not downhill: restart along the force
                d = -g;
                slope0 = g.dot(d);
            }
            // Secant search for phi'(a) = g(x + a d).d = 0 on a bracket [lo, hi] with
            // phi'(lo) < 0 < phi'(hi), expanding from `step` until bracketed; stop when
            // |phi'(a)| <= |phi'(0)| / 10.
            T lo = 0, slo = slope0, hi = 0, shi = 0, a = step, ut = 0;
            bool done = false;
            for (int k = 0; k < prm.line_search_evaluations && !done; ++k) {
                xt = x + a * d;
                ut = p.energy_gradient(xt, gt);
                ++r.evaluations;
                const T s = gt.dot(d);
                if (!isfinite(ut) || !isfinite(s)) { // too far: shrink towards lo
                    hi = a;
                    shi = std::numeric_limits<T>::infinity();
                } else if (abs(s) <= abs(slope0) / T(10)) {
                    done = true;
                    break;
                } else if (s < 0) {
                    lo = a;
                    slo = s;
                } else {
                    hi = a;
                    shi = s;
                }
                if (hi == T(0))
                    a *= T(4); // not bracketed yet
                else if (isfinite(shi))
                    a = lo + (hi - lo) * slo / (slo - shi); // secant root of phi'
                else
                    a = (lo + hi) / T(2);
                if (hi > T(0) && !(a > lo && a < hi))
                    a = (lo + hi) / T(2);
            }
            if (!done) {
                if (d == -g) // already steepest descent: give up
                    return stop(minimize::status::stalled, "line search found no point with "
                                                           "|phi'| <= |phi'(0)|/10");
                d = -g; // retry along the force, from the first trial step
                step = prm.first_step;
                continue;
            }
            step = a;
            // Polak-Ribiere+: beta = max(0, g_new.(g_new - g) / g.g).
            const T beta = max(T(0), gt.dot(gt - g) / g.squaredNorm());
            x = xt;
            r.energy = ut;
            g = gt;
            d = -g + beta * d;
        }
    }
};

// A quadratic U = 1/2 sum_i k_i (x_i - c_i)^2 with stiffnesses from 1 to 100: the minimum is c.
struct quadratic {
    using scalar = double;
    Eigen::VectorXd k, c;
    Eigen::Index dof() const { return k.size(); }
    double energy_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
        g = k.cwiseProduct(x - c);
        return 0.5 * (x - c).dot(g);
    }
};

template <int D>
void put(const char* what, double v) {
    std::printf("%dD %-34s %.10g\n", D, what, v);
}

template <int D>
void run(int n, double pressure, std::uint64_t seed) {
    using scene_type = scene<periodic<D>, repulsive_lj>; // the new scene
    static_assert(minimize::minimizer<conjugate_gradient, scene_type>);
    const repulsive_lj pot;

    // 1. The potential's derivatives against central differences of its value (h = 1e-6:
    //    truncation h^2 and round-off 1e-16/h, both near 1e-10 relative).
    double worst_d1 = 0, worst_d2 = 0;
    for (const double delta : {1e-4, 1e-3, 1e-2, 0.05, 0.1, 0.2}) {
        const double h = 1e-6 * delta;
        const double fd1 = (pot.value(delta + h) - pot.value(delta - h)) / (2 * h);
        const double fd2 = (pot.d1(delta + h) - pot.d1(delta - h)) / (2 * h);
        worst_d1 = std::max(worst_d1, std::abs(fd1 - pot.d1(delta)) / std::abs(pot.d1(delta)));
        worst_d2 = std::max(worst_d2, std::abs(fd2 - pot.d2(delta)) / std::abs(pot.d2(delta)));
    }
    put<D>("potential d1 vs differences", worst_d1);
    put<D>("potential d2 vs differences", worst_d2);
    put<D>("potential d2(0) * 72 eps", pot.d2(0.0) / (72 * pot.eps));

    // 2. The scene: gradient and Hessian against central differences along a random direction,
    //    in a dense random configuration (packing fraction 1.0: many overlaps).
    const Eigen::VectorXd radius = bidisperse_radii<double>(n);
    {
        const periodic<D> dense = cube_for_fraction<D, double>(radius, 1.0);
        scene_type s(dense, radius, pot);
        const Eigen::VectorXd x = random_positions<D, double>(dense, n, seed);
        std::mt19937_64 rng(seed);
        std::normal_distribution<double> normal;
        Eigen::VectorXd v(s.dof());
        for (Eigen::Index i = 0; i < v.size(); ++i)
            v[i] = normal(rng);
        v.normalize();
        const double h = 1e-6;
        Eigen::VectorXd g(s.dof()), gp(s.dof()), gm(s.dof());
        s.energy_gradient(x, g);
        const double up = s.energy_gradient(x + h * v, gp);
        const double um = s.energy_gradient(x - h * v, gm);
        put<D>("scene gradient vs differences",
               std::abs((up - um) / (2 * h) - g.dot(v)) / std::abs(g.dot(v)));
        const Eigen::VectorXd hv = s.hessian(x) * v, fd = (gp - gm) / (2 * h);
        put<D>("scene Hessian vs differences", (hv - fd).norm() / hv.norm());
    }

    // 3. The minimiser on a quadratic whose minimum is known.
    {
        quadratic q;
        q.k = Eigen::VectorXd::LinSpaced(D * n, 1.0, 100.0);
        q.c = Eigen::VectorXd::LinSpaced(D * n, -1.0, 1.0);
        Eigen::VectorXd x = Eigen::VectorXd::Zero(D * n);
        const auto r = conjugate_gradient::minimize(q, x, conjugate_gradient::params<double>{});
        put<D>("quadratic converged", double(r.converged()));
        put<D>("quadratic |x - c|", (x - q.c).norm());
        put<D>("quadratic iterations", double(r.iterations));
    }

    // 4. Jam with the new potential, once relaxing with FIRE 2.0 and once with the new
    //    minimiser: jam() takes any relax(scene, x) callable.
    const periodic<D> box = cube_for_fraction<D, double>(radius, 0.005);
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = pressure;
    const auto cg = [](auto& s, auto& x) {
        return conjugate_gradient::minimize(s, x, conjugate_gradient::params<double>{});
    };
    const auto fire = [](auto& s, auto& x) {
        return minimize::fire2(s, x, minimize::fire2_params<double>{});
    };
    scene_type s_fire(box, radius, pot);
    Eigen::VectorXd x_fire = random_positions<D, double>(box, n, seed);
    const auto j_fire = jam(s_fire, x_fire, prm, fire);
    scene_type s(box, radius, pot);
    Eigen::VectorXd x = random_positions<D, double>(box, n, seed);
    const auto j = jam(s, x, prm, cg);
    if (!j.converged || !j_fire.converged)
        throw std::runtime_error("jamming failed: " + j.diagnosis + j_fire.diagnosis);
    put<D>("jammed: pressure / target", s.pressure(x) / pressure);
    put<D>("jammed: max force", j.max_force);
    put<D>("FIRE 2.0 steps", double(j_fire.minimizer_iterations));
    put<D>("CG line searches", double(j.minimizer_iterations));
    put<D>("phi (CG) - phi (FIRE)", s.packing_fraction() - s_fire.packing_fraction());

    // 5. The modulus tensor of the new packing: linear response uses the pair term's strain
    //    derivatives, built from d1 and d2; finite strain relaxes with the new minimiser.
    const auto lr = elastic::linear_response(s, x);
    elastic::finite_strain_params<double> fp;
    fp.gamma = 1e-6;
    fp.scheme = elastic::difference::central;
    const auto fs = elastic::finite_strain(s, x, fp, cg);
    put<D>("linear response ok", double(lr.ok));
    put<D>("finite strain ok", double(fs.ok));
    put<D>("C^S finite vs linear", relative_difference(fs.C_stress, lr.C_stress));
    put<D>("C^E finite vs linear", relative_difference(fs.C_energy, lr.C_energy));
}

} // namespace

int main(int argc, char** argv) try {
    // Newton and linear response allocate and free large buffers at every call: keep them in
    // the process rather than fault their pages in again each time (core/allocator.hpp).
    granvox::keep_freed_memory();
    const int n = argc > 1 ? std::atoi(argv[1]) : 32;
    const double p = argc > 2 ? std::atof(argv[2]) : 1e-3;
    const long seed = argc > 3 ? std::atol(argv[3]) : 1;
    if (n < 2 || n % 2 || !(p > 0) || seed < 0) {
        std::fprintf(stderr, "04_custom_policies: N must be even and >= 2, PRESSURE > 0, "
                             "SEED >= 0\n");
        return 2;
    }
    run<2>(n, p, std::uint64_t(seed));
    run<3>(n, p, std::uint64_t(seed));
} catch (const std::exception& e) {
    std::fprintf(stderr, "04_custom_policies: %s\n", e.what());
    return 2;
}
