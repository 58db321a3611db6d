// Example 3: the elastic modulus tensor of a packing, by linear response and by finite strain.
//
// usage: 03_elastic_tensor [DIR=.]
//   reads DIR/packing_2d.h5 and DIR/packing_3d.h5, written by example 2
//
// The modulus tensor C says how the stress of the packing changes with a small strain e, once
// the grains have relaxed to force balance again: d sigma_n = C_mn de_m. Two definitions are in
// use. The stress definition C^S is the slope of the stress; the energy definition C^E the
// curvature of the energy, (1/V) d2U/de_m de_n. They differ by terms in the pre-stress sigma
// (docs/ELASTIC.md): for a packing at pressure p the difference is of order p, small against C
// only far above jamming. The paper uses C^S.
//
// Two ways to compute either:
//  - linear response (exact for an infinitesimal strain): the affine part d2U/de de minus the
//    relaxation Xi^T H^+ Xi, where H is the Hessian d2U/dx dx and Xi = d2U/dx de says how an
//    affine strain pushes the grains off balance. One sparse factorisation of H (rattlers and
//    the D translations removed exactly) gives every column at once.
//  - finite strain (the paper's protocol): deform the packing by each of the D(D+1)/2
//    elementary strains of size gamma, relax it, and difference the stresses (forward: the
//    strained state against the unstrained one; central: +gamma against -gamma).
// Finite strain is the slower and less accurate route: its error is truncation (of order gamma
// for forward, gamma^2 for central differences) plus the relaxation's force tolerance divided
// by gamma (1e-14 / 1e-9: the paper's step leaves a relative error near 1e-5), and a step large
// enough to change the contacts measures a secant across a rearrangement instead of the
// tangent (here gamma = 1e-3). The table at the end shows all three, against linear response,
// with the time each took. Run example 2 at p = 1e-4 to see the third come down to gamma =
// 1e-5, and a shear modulus C_xyxy below zero: near jamming a packing in a fixed cell has only
// about (excess contacts + 1) positive moduli. It is stable as it is (its Hessian is positive
// definite), but would shear away if its cell could (docs/ELASTIC.md).
//
// Output, for D = 2 and D = 3: one line "<D>D <quantity> <value>" per result, then the table
// "<D>D step <scheme> gamma <g> error <e> energy_error <e> seconds <s> iterations <i> ok <0|1>"
// (error: of C^S, energy_error: of C^E, both relative to linear response).
#include <cstdio>
#include <exception>
#include <string>

#include <granvox/core/allocator.hpp>
#include <granvox/elastic/finite_strain.hpp>
#include <granvox/elastic/linear_response.hpp>
#include <granvox/io/packing.hpp>
#include <granvox/io/scene_record.hpp>
#include <granvox/tensor/anisotropy.hpp>

namespace {

using namespace granvox;

template <int D>
void put(const char* what, double v) {
    std::printf("%dD %-30s %.10g\n", D, what, v);
}

template <int D>
void run(const std::string& dir) {
    // 1. The packing of example 2: a periodic cell, the radii, the positions. The scene is built
    //    from them as example 2 built it; io::grain_state flattens the positions into the state.
    const std::string path = dir + "/packing_" + std::to_string(D) + "d.h5";
    io::h5_file file(path, io::file_mode::read_only); // io::input_error if missing or damaged
    const io::packing_record<D> rec = io::read_packing<D, double>(file, "packing");
    periodic_scene<D> scene(periodic<D>(rec.cell), rec.radius);
    const Eigen::VectorXd x = io::grain_state(rec);

    // Linear response holds at force balance only: check it first.
    Eigen::VectorXd g(scene.dof());
    scene.energy_gradient(x, g);
    put<D>("max force", g.cwiseAbs().maxCoeff());
    put<D>("pressure", scene.pressure(x));

    // 2. Linear response. lr.ok is false when H has zero modes beyond the rattlers' and the
    //    translations' (an unjammed packing) or negative ones (not a minimum).
    const auto lr = elastic::linear_response(scene, x);
    put<D>("linear response ok", double(lr.ok));
    put<D>("rattlers", double(lr.rattlers));
    put<D>("linear response seconds", lr.seconds_total);
    // The smallest Hessian eigenvalues are a diagnostic of stability, off by default: the
    //    factorisation's negative pivots already say whether H has a negative direction. Asked
    //    for, four of them (Lanczos iterations with the factorisation) cost several times C:
    elastic::linear_response_params<double> with_eigenvalues;
    with_eigenvalues.hessian_eigenvalues = 4;
    const auto lq = elastic::linear_response(scene, x, with_eigenvalues);
    put<D>("smallest Hessian eigenvalue", lq.hessian_eigenvalues.at(0));
    put<D>("seconds with four eigenvalues", lq.seconds_total);
    put<D>("C with them: difference", relative_difference(lq.C_stress, lr.C_stress));
    put<D>("C^S_11", lr.C_stress(0, 0));
    put<D>("C^S_xyxy", lr.C_stress(voigt_size<D> - 1, voigt_size<D> - 1));

    // 3. The two definitions. C^E is symmetric by construction, C^S nearly so; their difference
    //    is fixed by the stress alone (elastic::stress_minus_energy), a check that the two were
    //    computed consistently.
    put<D>("C^S asymmetry", elastic::asymmetry<D>(lr.C_stress));
    put<D>("|C^S - C^E| / |C^S|", relative_difference(lr.C_stress, lr.C_energy));
    const voigt_matrix<D> predicted = elastic::stress_minus_energy<D>(lr.stress);
    put<D>("C^S - C^E vs prediction", relative_difference(lr.C_stress - lr.C_energy, predicted));
    const auto sym = [](const voigt_matrix<D>& c) {
        return voigt_matrix<D>((c + c.transpose()) / 2);
    };
    put<D>("A_G stress definition", anisotropy<D>(sym(lr.C_stress), convention::paper).A_G);
    put<D>("A_G energy definition", anisotropy<D>(lr.C_energy, convention::paper).A_G);

    // 4. Finite strain: the paper's step 1e-9 with forward differences, and larger steps with
    //    both schemes. Each relaxation uses the same minimiser settings as jamming (FIRE 2.0 to
    //    1e-14; finite_strain_params::relax).
    for (const auto scheme : {elastic::difference::forward, elastic::difference::central})
        for (const double gamma : {1e-3, 1e-5, 1e-7, 1e-9}) {
            elastic::finite_strain_params<double> fp;
            fp.gamma = gamma;
            fp.scheme = scheme;
            const auto fs = elastic::finite_strain(scene, x, fp);
            std::printf("%dD step %-7s gamma %.0e error %.3e energy_error %.3e seconds %.4f "
                        "iterations %ld ok %d\n",
                        D, std::string(to_string(scheme)).c_str(), gamma,
                        relative_difference(fs.C_stress, lr.C_stress),
                        relative_difference(fs.C_energy, lr.C_energy), fs.seconds, fs.iterations,
                        int(fs.ok));
        }
}

} // namespace

int main(int argc, char** argv) try {
    // Newton and linear response allocate and free large buffers at every call: keep them in
    // the process rather than fault their pages in again each time (core/allocator.hpp).
    granvox::keep_freed_memory();
    const std::string dir = argc > 1 ? argv[1] : ".";
    run<2>(dir);
    run<3>(dir);
} catch (const std::exception& e) {
    std::fprintf(stderr, "03_elastic_tensor: %s\n", e.what());
    return 2;
}
