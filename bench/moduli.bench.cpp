/// @file moduli.bench.cpp  Speed against error of the elastic tensor: the paper's finite-strain
/// protocol (several steps gamma, schemes and force tolerances) and linear response, against a
/// reference (linear response in long double on the same packing).
///
/// usage: bench_moduli [DIMS=2,3] [NS=64,256,1024] [PS=1e-7,1e-4,1e-2] [SEED=1] [MODE=all]
/// MODE linear skips the finite-strain protocol (for the crossover of the factorisations).
/// Prints one CSV line per (D, N, p, method): time to C and the relative Frobenius error of the
/// stress and energy definitions. Linear response runs with each factorisation built (scheme
/// column: simplicial, supernodal) and with the automatic choice ("automatic:<the one used>");
/// factor_seconds is its factorisation's share of the time; gradient_seconds the time of one
/// energy and gradient evaluation of the packing (the unit of work of a FIRE step).
/// tools/plot_moduli_bench.py draws error against time.
#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "granvox/core/allocator.hpp"
#include "granvox/elastic/finite_strain.hpp"
#include "granvox/elastic/linear_response.hpp"
#include "granvox/minimize/fire.hpp"
#include "granvox/packing/jamming.hpp"

namespace {

using namespace granvox;

template <class V>
std::vector<V> parse_list(const char* s) {
    std::vector<V> out;
    std::stringstream ss(s);
    for (std::string tok; std::getline(ss, tok, ',');)
        out.push_back(V(std::stod(tok)));
    return out;
}

template <int D>
void run(int n, double p, std::uint64_t seed, bool finite) {
    using L = long double;
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = p;
    const auto r = bidisperse_radii<double>(n);
    const auto box = cube_for_fraction<D, double>(r, prm.phi_start);
    periodic_scene<D, harmonic, double> s(box, r);
    Eigen::VectorXd x = random_positions<D, double>(box, n, seed);
    const auto t0 = std::chrono::steady_clock::now();
    const auto jr = jam(s, x, prm, [](auto& sc, auto& y) { return minimize::fire2(sc, y); });
    const double t_jam =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!jr.converged) {
        std::fprintf(stderr, "D=%d N=%d p=%g: jamming failed: %s\n", D, n, p, jr.diagnosis.c_str());
        return;
    }
    // Reference: the same packing in long double (exact conversion).
    periodic_scene<D, harmonic, L> sl(periodic<D, L>(s.boundary().cell().template cast<L>()),
                                      s.radius().template cast<L>());
    const Eigen::Matrix<L, Eigen::Dynamic, 1> xl = x.template cast<L>();
    const auto ref = elastic::linear_response(sl, xl);
    const auto err = [&](const voigt_matrix<D, double>& c, const voigt_matrix<D, L>& cr) {
        return double((c.template cast<L>() - cr).norm() / cr.norm());
    };
    const auto net = analyse_contacts<D, double>(s.contacts(x), n);
    // The unit of work of the finite-strain protocol: one energy and gradient (best of 20).
    double t_grad = 1e300;
    {
        Eigen::VectorXd g(x.size());
        for (int rep = 0; rep < 20; ++rep) {
            const auto ts = std::chrono::steady_clock::now();
            s.energy_gradient(x, g);
            t_grad = std::min(
                t_grad,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count());
        }
    }
    auto line = [&](const char* method, double gamma, const char* scheme, double tol, double secs,
                    double es, double ee, long relax, long iters, bool ok, double factor_secs) {
        std::printf(
            "%d,%d,%.1e,%ld,%ld,%s,%.1e,%s,%.1e,%.6e,%.3e,%.3e,%ld,%ld,%d,%.3f,%d,%.6e,%.6e\n", D,
            n, p, net.n_rattlers, net.excess(), method, gamma, scheme, tol, secs, es, ee, relax,
            iters, int(ok), t_jam, int(ref.ok), factor_secs, t_grad);
        std::fflush(stdout);
    };
    // Linear response in double, each factorisation (linalg/factorisation.hpp) and the automatic
    // choice: best of 5 (it is fast; the first call warms the caches). scheme = factorisation.
    std::vector<linalg::factorisation> facts = {linalg::factorisation::simplicial};
    if constexpr (linalg::have_supernodal<double>)
        facts.push_back(linalg::factorisation::supernodal);
    facts.push_back(linalg::factorisation::automatic);
    for (const auto f : facts) {
        double best = 1e300, best_factor = 0;
        elastic::linear_response_result<D, double> lr;
        elastic::linear_response_params<double> lp;
        lp.hessian_eigenvalues = 0; // time to C alone
        lp.factorisation = f;
        for (int rep = 0; rep < 5; ++rep) {
            const auto ts = std::chrono::steady_clock::now();
            lr = elastic::linear_response(s, x, lp);
            const double t =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
            if (t < best) {
                best = t;
                best_factor = lr.seconds_factor;
            }
        }
        const std::string name = f == linalg::factorisation::automatic
                                     ? "automatic:" + lr.factorisation
                                     : std::string(linalg::to_string(f));
        line("linear", 0, name.c_str(), 0, best, err(lr.C_stress, ref.C_stress),
             err(lr.C_energy, ref.C_energy), 0, 0, lr.ok, best_factor);
    }
    if (!finite)
        return;
    struct variant {
        double gamma;
        elastic::difference scheme;
        double tol;
    };
    const std::vector<variant> variants = {
        {1e-9, elastic::difference::forward, 1e-14}, // the paper's protocol
        {1e-7, elastic::difference::forward, 1e-14}, {1e-5, elastic::difference::forward, 1e-14},
        {1e-7, elastic::difference::forward, 1e-12}, {1e-6, elastic::difference::central, 1e-14},
        {1e-4, elastic::difference::central, 1e-14},
    };
    for (const auto& v : variants) {
        elastic::finite_strain_params<double> fp;
        fp.gamma = v.gamma;
        fp.scheme = v.scheme;
        minimize::fire2_params<double> mp;
        mp.force_tol = v.tol;
        const auto fs = elastic::finite_strain(
            s, x, fp, [&](auto& sc, auto& y) { return minimize::fire2(sc, y, mp); });
        line("finite", v.gamma, v.scheme == elastic::difference::central ? "central" : "forward",
             v.tol, fs.seconds, err(fs.C_stress, ref.C_stress), err(fs.C_energy, ref.C_energy),
             fs.relaxations, fs.iterations, fs.ok, 0.0);
    }
}

} // namespace

int main(int argc, char** argv) {
    // Both methods run in this process with the same allocator setting (core/allocator.hpp).
    granvox::keep_freed_memory();
    const auto dims = parse_list<int>(argc > 1 ? argv[1] : "2,3");
    const auto ns = parse_list<int>(argc > 2 ? argv[2] : "64,256,1024");
    const auto ps = parse_list<double>(argc > 3 ? argv[3] : "1e-7,1e-4,1e-2");
    const std::uint64_t seed = argc > 4 ? std::uint64_t(std::stoull(argv[4])) : 1;
    const std::string mode = argc > 5 ? argv[5] : "all";
    if (mode != "all" && mode != "linear") {
        std::fprintf(stderr, "bench_moduli: MODE must be all or linear, got '%s'\n", mode.c_str());
        return 2;
    }
    for (const int n : ns)
        if (n < 2 || n % 2) {
            std::fprintf(stderr, "bench_moduli: N must be even and >= 2\n");
            return 2;
        }
    std::printf("D,N,p,rattlers,excess,method,gamma,scheme,tol,seconds,err_stress,err_energy,"
                "relaxations,iterations,ok,jam_seconds,ref_ok,factor_seconds,gradient_seconds\n");
    for (const int d : dims)
        for (const int n : ns)
            for (const double p : ps) {
                if (d == 2)
                    run<2>(n, p, seed, mode == "all");
                else if (d == 3)
                    run<3>(n, p, seed, mode == "all");
            }
}
