/// @file voxel_ensemble.cpp  Grains inside one voxel: an ensemble of single-voxel packings with
/// fixed (FIX) or flexible (FLEX) walls, their elastic tensors and anisotropy over pressure (the
/// data of the paper's Fig. 4).
///
/// What it does, for each voxel kind, N and seed:
///  1. build the voxel: a parallelepiped whose edge vectors have the paper's angles (cubic
///     90/90/90, rhombohedral 75/75/75, triclinic 75/60/45 degrees), scaled so that the grains
///     fill a packing fraction of 0.005; the grains are placed uniformly inside it;
///  2. jam it at the lowest pressure with the fast protocol (damped Newton, minimize/newton.hpp, to
///     a max force of 1e-14 after every step; FIRE 2.0, the paper's minimiser, by option). FLEX:
///     the walls' vertices are free while jamming, so the voxel relaxes its shape against the
///     grains and its edge springs and hinges (paper Eq. (3)); they are held from then on, as in
///     the paper;
///  3. compress through log-spaced pressures with the voxel's shape fixed (every change of the
///     packing fraction is a change of length unit, scene::dilate), and at each pressure measure
///     C by linear response (stress definition, the paper's) and its anisotropy A_G, A_C.
///
/// One CSV line per packing and pressure, flushed as it goes; `network` is a fingerprint of the
/// contact list (analysis/contacts.hpp), equal along a stretch of pressures with the same contacts
/// (tools/plot_voxels.py plots A_G against A_C coloured by p N^2, the ensemble means beside the PBC
/// curve, and fits G = G_0 + lambda_c p within each contact network).
///
/// usage: voxel_ensemble DIM KIND NS SEEDS [PRESSURES=30] [PMIN=1e-7] [PMAX=1e-2] [FIRST_SEED=1]
///                       [MINIMIZER=newton]
///   KIND: fix-cubic | fix-rhombohedral | fix-triclinic | flex-cubic (2D: fix-cubic, flex-cubic)
///   NS:   comma-separated grain numbers, e.g. 4,8,12,16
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
#include "granvox/packing/voxel_start.hpp"
#include "granvox/tensor/anisotropy.hpp"

namespace {

using namespace granvox;

/// One ensemble member through every pressure. Scene is fixed_scene<D> or flexible_scene<D>: the
/// same code runs for both, and for D = 2 and 3.
template <class Scene>
bool member(const char* kind, int n, int seed, const mat<Scene::dim, double>& shape, int np,
            double pmin, double pmax, minimize::method m) {
    constexpr int D = Scene::dim;
    const auto t0 = std::chrono::steady_clock::now();
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.minimiser.which = m;
    // A jamming run takes ~450-700 protocol steps; a few FLEX members, whose free vertices let the
    // voxel's volume follow the relaxation, wander around p_t for thousands: give up on them
    // after 5000 (reported on stderr) rather than after the default 200000.
    prm.max_steps = 5000;
    // The voxel: unit edges with the chosen angles, scaled to the starting packing fraction,
    // grains uniform inside; FLEX: every vertex free while the packing jams (the state grows by
    // D coordinates a vertex).
    auto [s, x] = voxel_start<Scene>(bidisperse_radii<double>(n), prm.fast_phi_start_3d, shape,
                                     std::uint64_t(seed));
    for (int k = 0; k < np; ++k) {
        prm.target_pressure =
            pmin * std::pow(pmax / pmin, np > 1 ? double(k) / double(np - 1) : 0.0);
        const auto jr = jam(s, x, prm);
        if (!jr.converged) {
            std::fprintf(stderr, "%s D=%d N=%d seed %d p_t %.3e: %s\n", kind, D, n, seed,
                         prm.target_pressure, jr.diagnosis.c_str());
            return false;
        }
        // FLEX: hold the vertices where the jammed packing left them.
        if constexpr (Scene::boundary_type::flexible)
            if (s.free_vertices() > 0)
                x = s.hold_vertices(x);
        // Linear response: exact at linear order; rattlers (fewer than D + 1 contacts, wall
        // contacts counted) are taken out; inside walls there is no translation zero mode.
        const auto lr = elastic::linear_response(s, x);
        const auto C = voigt_matrix<D, double>((lr.C_stress + lr.C_stress.transpose()) / 2);
        const auto a = anisotropy<D, double>(C, convention::paper);
        const double p = s.pressure(x);
        const auto net = contact_network_of(s, x);
        const auto fingerprint = network_fingerprint(net.contacts);
        const double secs = seconds_since(t0);
        std::printf("%s,%d,%d,%d,%d,%.6e,%.10e,%.6e,%.10f,%ld,%ld,%ld,%ld,%.10e,%.10e,%.10e,"
                    "%.10e,%.10e,%.10e,%.10e,%.10e,%d,%016llx,%.3f\n",
                    kind, D, n, seed, k, prm.target_pressure, p, p * n * n, s.packing_fraction(x),
                    net.n_contacts, net.n_wall_contacts, net.n_rattlers, net.excess(), a.G_DC,
                    a.G_AC, a.B_DC, a.U_DC, a.U_AC, a.A_G, a.A_C,
                    elastic::moduli_eigenvalues<D, double>(lr.C_stress)[0], int(lr.ok),
                    static_cast<unsigned long long>(fingerprint), secs);
        std::fflush(stdout);
    }
    return true;
}

template <int D>
int run(const std::string& kind, const std::vector<int>& ns, int seeds, int np, double pmin,
        double pmax, int first, minimize::method m) {
    const bool flex = kind.rfind("flex-", 0) == 0;
    const std::string shape_name = kind.substr(kind.find('-') + 1);
    mat<D, double> shape;
    try {
        const voxel_shape vs = voxel_shape_names.parse(shape_name);
        if constexpr (D == 2)
            shape = voxel_cell<2, double>(voxel_angles<2>(vs));
        else
            shape = voxel_cell<3, double>(voxel_angles<3>(vs));
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "voxel_ensemble: %s\n", e.what());
        return 2;
    }
    std::printf("kind,D,N,seed,k,p_target,p,pN2,phi,contacts,wall_contacts,rattlers,excess,G_DC,"
                "G_AC,B_DC,U_DC,U_AC,A_G,A_C,min_eig_C,lr_ok,network,seconds\n");
    std::fflush(stdout);
    int failed = 0;
    for (const int n : ns)
        for (int seed = first; seed < first + seeds; ++seed)
            failed +=
                flex ? !member<flexible_scene<D>>(kind.c_str(), n, seed, shape, np, pmin, pmax, m)
                     : !member<fixed_scene<D>>(kind.c_str(), n, seed, shape, np, pmin, pmax, m);
    if (failed)
        std::fprintf(stderr, "voxel_ensemble: %d members failed (reported above)\n", failed);
    return failed ? 1 : 0;
}

} // namespace

int main(int argc, char** argv) {
    granvox::keep_freed_memory();
    if (argc < 5) {
        std::fprintf(stderr, "usage: voxel_ensemble DIM KIND NS SEEDS [PRESSURES=30] [PMIN=1e-7] "
                             "[PMAX=1e-2] [FIRST_SEED=1] [MINIMIZER=newton]\n");
        return 2;
    }
    const int dim = std::atoi(argv[1]);
    const std::string kind = argv[2];
    std::vector<int> ns;
    std::stringstream ss(argv[3]);
    for (std::string tok; std::getline(ss, tok, ',');)
        ns.push_back(std::atoi(tok.c_str()));
    const int seeds = std::atoi(argv[4]);
    const int np = argc > 5 ? std::atoi(argv[5]) : 30;
    const double pmin = argc > 6 ? std::atof(argv[6]) : 1e-7;
    const double pmax = argc > 7 ? std::atof(argv[7]) : 1e-2;
    const int first = argc > 8 ? std::atoi(argv[8]) : 1;
    minimize::method m = minimize::method::newton;
    try {
        if (argc > 9)
            m = minimize::method_names.parse(argv[9]);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "voxel_ensemble: %s\n", e.what());
        return 2;
    }
    bool bad = (dim != 2 && dim != 3) || seeds < 1 || np < 1 || !(pmin > 0) || !(pmax >= pmin) ||
               (kind.rfind("fix-", 0) != 0 && kind.rfind("flex-", 0) != 0);
    for (const int n : ns)
        bad = bad || n < 2 || n % 2;
    if (bad || ns.empty()) {
        std::fprintf(stderr, "voxel_ensemble: need DIM 2|3, KIND fix-<shape>|flex-<shape>, even "
                             "N >= 2, SEEDS >= 1, 0 < PMIN <= PMAX\n");
        return 2;
    }
    return dim == 2 ? run<2>(kind, ns, seeds, np, pmin, pmax, first, m)
                    : run<3>(kind, ns, seeds, np, pmin, pmax, first, m);
}
