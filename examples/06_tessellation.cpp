// Example 6: a tessellation of voxel packings, and how its elastic tensor relates to its voxels'.
//
// usage: 06_tessellation [N_I=8] [PN2=1] [PACKINGS=3]
//
// A large packing is expensive to jam and its anisotropy averages away; the paper's idea is to
// build a large sample from small ones: jam N_I grains in each of a few voxels with fixed walls
// (a library), then tile space with copies of those voxels, n per side, sharing their walls. Each
// voxel's grains see only their own voxel's walls and grains; the shared walls are a mesh whose
// interior vertices are free, with the FLEX shape energy of example 5, and the whole is relaxed
// to force balance before C is measured over its volume. The paper asks whether such a
// tessellation preserves the anisotropy of its voxels:
//  - homogeneous (one packing in every voxel): C_tess should equal the voxel's own C;
//  - layered (packing k below, l above): C_tess should be near the mean (C_k + C_l) / 2.
// packing/tessellate.hpp does the assembly (tessellate), freeing, relaxation and measurement
// (simulate_tessellation) and the reference (tessellation_reference: each voxel's packing alone
// in held walls, the mean over the voxels).
//
// Pressures are given as p N_I^2, the scaling variable of the paper (a voxel of N_I grains at
// p = PN2 / N_I^2).
//
// Output, for D = 2 and D = 3: one line "<D>D <quantity> <value>" per result.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <granvox/core/allocator.hpp>
#include <granvox/packing/tessellate.hpp>
#include <granvox/tensor/report.hpp>

namespace {

using namespace granvox;

template <int D>
void put(const char* what, double v) {
    std::printf("%dD %-36s %.10g\n", D, what, v);
}

template <int D>
void run(int n_i, double pn2, int packings) {
    // 1. The library: `packings` packings of N_I grains, each jammed alone in a cubic FIX voxel
    //    (seeds 1, 2, ...; damped Newton to a max force of 1e-14 after every step).
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.minimiser.which = minimize::method::newton;
    prm.target_pressure = pn2 / (double(n_i) * n_i);
    int failed = 0;
    std::string why;
    const auto library =
        jam_voxel_library<D>(n_i, packings, 1, prm, mat<D, double>::Identity(), &failed, &why);
    put<D>("library packings", double(library.size()));
    if (library.size() < 2)
        throw std::runtime_error("fewer than two voxel packings jammed: " + why);

    // 2. Homogeneous 2^D tessellations: packing k in every voxel. The interior vertex (vertices
    //    in 3D) is free; simulate_tessellation relaxes and measures (linear response, stress
    //    definition), and says whether the result is unjammed.
    const elastic::measure_params<double> measure; // as simulate_tessellation measures
    double worst = 0;
    for (int k = 0; k < int(library.size()); ++k) {
        const auto assign = tessellation_assignment<D>(tessellation_pattern::homogeneous, 2, k, k);
        const auto sim = simulate_tessellation(library, assign, 2);
        if (sim.unjammed || !sim.relaxation.converged())
            throw std::runtime_error(
                "homogeneous tessellation " + std::to_string(k) +
                (sim.unjammed ? " unjammed: " + *sim.unjammed : std::string(" did not relax")));
        const auto ref = tessellation_reference(library, assign, measure);
        worst = std::max(worst, relative_difference(sim.m.C(), ref));
        if (k == 0) {
            put<D>("grains in the tessellation", double(sim.scene.size()));
            put<D>("free vertices", double(sim.scene.free_vertices()));
            put<D>("max force after relaxation", sim.relaxation.max_force);
            put<D>("A_G homogeneous (packing 0)", sim.m.report.a.A_G);
            put<D>("A_G voxel alone (packing 0)", anisotropy<D>(ref, convention::paper).A_G);
        }
    }
    put<D>("homogeneous |C_tess - C_vox|/|C_vox|", worst);

    // 3. A layered tessellation: packing 0 in the lower voxels, packing 1 in the upper ones,
    //    against the mean of the two voxels' C.
    const auto layers = tessellation_assignment<D>(tessellation_pattern::layers, 2, 0, 1);
    const auto sim = simulate_tessellation(library, layers, 2);
    const auto ref = tessellation_reference(library, layers, measure);
    put<D>("layered relaxed", double(sim.relaxation.converged()));
    put<D>("layered unjammed", double(sim.unjammed.has_value()));
    put<D>("layered |C_tess - C_mean|/|C_mean|", relative_difference(sim.m.C(), ref));
    put<D>("layered A_G", sim.m.report.a.A_G);
    put<D>("voxel mean A_G", analyse<D>(ref, convention::paper).a.A_G);
}

} // namespace

int main(int argc, char** argv) try {
    // Newton and linear response allocate and free large buffers at every call: keep them in
    // the process rather than fault their pages in again each time (core/allocator.hpp).
    granvox::keep_freed_memory();
    const int n_i = argc > 1 ? std::atoi(argv[1]) : 8;
    const double pn2 = argc > 2 ? std::atof(argv[2]) : 1.0;
    const int packings = argc > 3 ? std::atoi(argv[3]) : 3;
    if (n_i < 2 || n_i % 2 || !(pn2 > 0) || packings < 2) {
        std::fprintf(stderr,
                     "06_tessellation: N_I must be even and >= 2, PN2 > 0, PACKINGS >= 2\n");
        return 2;
    }
    run<2>(n_i, pn2, packings);
    run<3>(n_i, pn2, packings);
} catch (const std::exception& e) {
    std::fprintf(stderr, "06_tessellation: %s\n", e.what());
    return 2;
}
