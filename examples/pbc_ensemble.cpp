/// @file pbc_ensemble.cpp  A small ensemble of periodic packings: for each N and seed, jam at
/// the lowest pressure, then compress through log-spaced pressures with the cell fixed and
/// measure C (linear response, stress definition = the paper's) and its anisotropy at each.
/// One CSV line per packing and pressure, flushed as it goes (tools/plot_ensemble.py plots the
/// ensemble means of A_G and A_C against p N^2, the paper's Fig. 2c); `network` fingerprints the
/// contact list (analysis/contacts.hpp).
///
/// usage: pbc_ensemble DIM NS SEEDS [PRESSURES=30] [PMIN=1e-7] [PMAX=1e-2] [FIRST_SEED=1]
///   NS: comma-separated grain numbers, e.g. 16,32,64
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "granvox/core/allocator.hpp"
#include "granvox/core/clock.hpp"
#include "granvox/elastic/linear_response.hpp"
#include "granvox/minimize/fire.hpp"
#include "granvox/packing/jamming.hpp"
#include "granvox/tensor/anisotropy.hpp"

namespace {

using namespace granvox;

template <int D>
int run(const std::vector<int>& ns, int seeds, int np, double pmin, double pmax, int first) {
    std::printf("D,N,seed,k,p_target,p,pN2,phi,contacts,rattlers,excess,G_DC,G_AC,B_DC,U_DC,U_AC,"
                "A_G,A_C,min_eig_C,lr_ok,network,seconds\n");
    std::fflush(stdout);
    auto relax = [](auto& s, auto& x) { return minimize::fire2(s, x); };
    for (const int n : ns)
        for (int seed = first; seed < first + seeds; ++seed) {
            const auto t0 = std::chrono::steady_clock::now();
            jamming_params<double> prm;
            prm.protocol = jamming_protocol::fast;
            const auto r = bidisperse_radii<double>(n);
            const auto box = cube_for_fraction<D, double>(r, prm.phi_start);
            periodic_scene<D, harmonic, double> s(box, r);
            Eigen::VectorXd x = random_positions<D, double>(box, n, std::uint64_t(seed));
            for (int k = 0; k < np; ++k) {
                prm.target_pressure =
                    pmin * std::pow(pmax / pmin, np > 1 ? double(k) / double(np - 1) : 0.0);
                const auto jr = jam(s, x, prm, relax);
                if (!jr.converged) {
                    std::fprintf(stderr, "D=%d N=%d seed %d p_t %.3e: %s\n", D, n, seed,
                                 prm.target_pressure, jr.diagnosis.c_str());
                    break;
                }
                const auto lr = elastic::linear_response(s, x);
                const auto C = voigt_matrix<D, double>((lr.C_stress + lr.C_stress.transpose()) / 2);
                const auto a = anisotropy<D, double>(C, convention::paper);
                const double p = s.pressure(x);
                const auto net = contact_network_of(s, x);
                const double secs = seconds_since(t0);
                std::printf("%d,%d,%d,%d,%.6e,%.10e,%.6e,%.10f,%ld,%ld,%ld,%.10e,%.10e,%.10e,"
                            "%.10e,%.10e,%.10e,%.10e,%.10e,%d,%016llx,%.3f\n",
                            D, n, seed, k, prm.target_pressure, p, p * n * n, s.packing_fraction(),
                            net.n_contacts, net.n_rattlers, net.excess(), a.G_DC, a.G_AC, a.B_DC,
                            a.U_DC, a.U_AC, a.A_G, a.A_C,
                            elastic::moduli_eigenvalues<D, double>(lr.C_stress)[0], int(lr.ok),
                            static_cast<unsigned long long>(network_fingerprint(net.contacts)),
                            secs);
                std::fflush(stdout);
            }
        }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    granvox::keep_freed_memory();
    if (argc < 4) {
        std::fprintf(stderr, "usage: pbc_ensemble DIM NS SEEDS [PRESSURES=30] [PMIN=1e-7] "
                             "[PMAX=1e-2] [FIRST_SEED=1]\n");
        return 2;
    }
    const int dim = std::atoi(argv[1]);
    std::vector<int> ns;
    std::stringstream ss(argv[2]);
    for (std::string tok; std::getline(ss, tok, ',');)
        ns.push_back(std::atoi(tok.c_str()));
    const int seeds = std::atoi(argv[3]);
    const int np = argc > 4 ? std::atoi(argv[4]) : 30;
    const double pmin = argc > 5 ? std::atof(argv[5]) : 1e-7;
    const double pmax = argc > 6 ? std::atof(argv[6]) : 1e-2;
    const int first = argc > 7 ? std::atoi(argv[7]) : 1;
    bool bad = (dim != 2 && dim != 3) || seeds < 1 || np < 1 || !(pmin > 0) || !(pmax >= pmin);
    for (const int n : ns)
        bad = bad || n < 2 || n % 2;
    if (bad || ns.empty()) {
        std::fprintf(stderr, "pbc_ensemble: need DIM 2|3, even N >= 2, SEEDS >= 1, "
                             "0 < PMIN <= PMAX\n");
        return 2;
    }
    return dim == 2 ? run<2>(ns, seeds, np, pmin, pmax, first)
                    : run<3>(ns, seeds, np, pmin, pmax, first);
}
