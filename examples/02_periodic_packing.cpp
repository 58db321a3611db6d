// Example 2: a jammed periodic packing.
//
// usage: 02_periodic_packing [OUTDIR=.] [N=64] [PRESSURE=1e-2] [SEED=1]
//   writes OUTDIR/packing_2d.h5, packing_3d.h5 (read by example 3 and `granvox moduli`) and
//   OUTDIR/packing_2d.xyz, packing_3d.xyz (extended XYZ: open them in OVITO)
//
// The grains are soft frictionless disks (2D) or spheres (3D) that repel when they overlap:
// U = eps/2 (1 - r_ij/sigma_ij)^2 for r_ij < sigma_ij = R_i + R_j (the paper's Eq. (1); the
// unit of length is the small diameter, of energy eps). Half of them have diameter 1, half 1.4,
// which keeps them from crystallising. They live in a periodic cell: a grain leaving on one
// side enters on the other, and every grain sees every periodic image of the others.
//
// A packing is jammed when the grains, pushed together, can no longer rearrange without
// overlapping more: it resists compression and shear, and carries a pressure p > 0 at force
// balance. The jamming protocol places the grains at random in a dilute cell, then compresses
// (the cell and the positions shrink affinely) and relaxes the energy to force balance after
// every step until p is within 1e-3 of the target. Relaxing means minimising U(x) over the
// positions x until the largest force component is below 1e-14 (FIRE 2.0, the paper's
// minimiser). The fast protocol used here brackets the target and interpolates in
// p^(1/(alpha - 1)), which is nearly linear in the packing fraction above jamming; the paper's
// protocol (jamming_protocol::paper) takes thousands of small steps to the same states.
//
// At force balance some grains carry no force: rattlers, caged by their neighbours with fewer
// than D + 1 contacts. The others form the contact network; a jammed network has at least the
// isostatic number of contacts D (N' - 1) + 1 (N' grains that are not rattlers), one per degree
// of freedom beyond the D translations, plus one.
//
// Step 9 reaches the same target by minimising the enthalpy U + p V with the cell's scale free.
//
// Output, for D = 2 and D = 3: one line "<D>D <quantity> <value>" per result.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <granvox/analysis/contacts.hpp>
#include <granvox/io/extxyz.hpp>
#include <granvox/io/packing.hpp>
#include <granvox/io/scene_record.hpp>
#include <granvox/packing/jamming.hpp>

namespace {

using namespace granvox;

template <int D>
void put(const char* what, double v) {
    std::printf("%dD %-28s %.10g\n", D, what, v);
}

template <int D>
void run(const std::string& dir, int n, double pressure, std::uint64_t seed) {
    // 1. The grains and the cell. bidisperse_radii gives N/2 radii 0.5 then N/2 radii 0.7;
    //    cube_for_fraction the square or cube in which they fill a packing fraction of 0.005.
    const Eigen::VectorXd radius = bidisperse_radii<double>(n);
    const periodic<D> box = cube_for_fraction<D, double>(radius, 0.005);

    // 2. The scene: grains in that cell with the harmonic potential, periodic_scene<D> =
    //    scene<periodic<D>, harmonic>. Its state is a flat vector: grain k's coordinates at
    //    D k ... D k + D - 1. random_positions is deterministic for a seed.
    periodic_scene<D> scene(box, radius);
    Eigen::VectorXd x = random_positions<D, double>(box, n, seed);

    // 3. Jam. jamming_params holds the protocol, the target and the minimiser (FIRE 2.0 to a
    //    max force of 1e-14 by default: prm.minimiser.which, .force_tol, .dt0).
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = pressure;
    const jamming_result<double> j = jam(scene, x, prm);
    if (!j.converged)
        throw std::runtime_error("jamming failed: " + j.diagnosis);
    put<D>("minimisations", double(j.steps));
    put<D>("FIRE steps", double(j.minimizer_iterations));
    put<D>("pressure / target", scene.pressure(x) / pressure);
    put<D>("packing fraction", scene.packing_fraction());

    // 4. Force balance, checked from the scene itself: energy_gradient returns U and writes
    //    g = dU/dx, the negative of the forces.
    Eigen::VectorXd g(scene.dof());
    const double u = scene.energy_gradient(x, g);
    put<D>("energy per grain", u / n);
    put<D>("max force", g.cwiseAbs().maxCoeff());

    // 5. The stress (virial, compression positive): the pressure is its trace over D. The shear
    //    stresses are a few per cent of p, not zero: a finite packing is anisotropic, and the
    //    jamming protocol holds the cell's shape, not its stress.
    const mat<D, double> sigma = scene.stress(x);
    put<D>("pressure", sigma.trace() / D);
    put<D>("shear stress xy / p", sigma(0, 1) / (sigma.trace() / D));

    // 6. Contacts and rattlers.
    const auto net = contact_network_of(scene, x);
    put<D>("contacts", double(net.n_contacts));
    put<D>("isostatic contacts", double(net.isostatic_count()));
    put<D>("excess contacts", double(net.excess()));
    put<D>("rattlers", double(net.n_rattlers));

    // 7. Save. io::record_of collects the state (positions, radii, cell, potential); the
    //    protocol and results maps carry anything else, as attributes of the HDF5 group
    //    (docs/FORMAT.md). The XYZ file is for looking at the packing.
    io::packing_record<D> rec = io::record_of(scene, x);
    rec.seed = seed;
    rec.protocol_name = "fast";
    rec.protocol = {{"target_pressure", pressure}, {"force_tolerance", prm.minimiser.force_tol}};
    rec.results = {{"pressure", scene.pressure(x)},
                   {"max_force", j.max_force},
                   {"contacts", double(net.n_contacts)}};
    const std::string stem = dir + "/packing_" + std::to_string(D) + "d";
    {
        io::h5_file file(stem + ".h5", io::file_mode::create);
        io::write_packing(file, "packing", rec);
    }
    io::write_extxyz(stem + ".xyz", rec);

    // 8. Read it back: the stored state is the state, bit for bit.
    io::h5_file file(stem + ".h5", io::file_mode::read_only);
    const auto back = io::read_packing<D, double>(file, "packing");
    put<D>("read back identical",
           double(io::grain_state(back) == x && back.cell == scene.boundary().cell()));

    // 9. The same target by the enthalpy route (jamming_protocol::enthalpy, periodic cells):
    //    the placement is quenched at a packing fraction above jamming, then the enthalpy
    //    H = U + p_t V is minimised over the positions and the scale of the cell (its shape
    //    held) in one minimisation. dH/d ln(cell scale) = D V (p_t - p), so its minimum is force
    //    balance at p = p_t to round-off, where pressure control by steps of the packing
    //    fraction stops within 1e-3 after hundreds of minimisations. Another path, another
    //    packing of the same ensemble (docs/BENCHMARKS.md compares the ensembles).
    periodic_scene<D> scene2(box, radius);
    Eigen::VectorXd x2 = random_positions<D, double>(box, n, seed);
    prm.protocol = jamming_protocol::enthalpy;
    const jamming_result<double> e = jam(scene2, x2, prm);
    if (!e.converged)
        throw std::runtime_error("enthalpy jamming failed: " + e.diagnosis);
    put<D>("enthalpy minimisations", double(e.steps));
    put<D>("enthalpy FIRE steps", double(e.minimizer_iterations));
    put<D>("enthalpy pressure / target", scene2.pressure(x2) / pressure);
    put<D>("enthalpy max force", e.max_force);
    put<D>("enthalpy packing fraction", scene2.packing_fraction());
}

} // namespace

int main(int argc, char** argv) try {
    const std::string dir = argc > 1 ? argv[1] : ".";
    const int n = argc > 2 ? std::atoi(argv[2]) : 64;
    const double p = argc > 3 ? std::atof(argv[3]) : 1e-2;
    const long seed = argc > 4 ? std::atol(argv[4]) : 1;
    if (n < 2 || n % 2 || !(p > 0) || seed < 0) {
        std::fprintf(stderr, "02_periodic_packing: N must be even and >= 2, PRESSURE > 0, "
                             "SEED >= 0\n");
        return 2;
    }
    run<2>(dir, n, p, std::uint64_t(seed));
    run<3>(dir, n, p, std::uint64_t(seed));
} catch (const std::exception& e) {
    std::fprintf(stderr, "02_periodic_packing: %s\n", e.what());
    return 2;
}
