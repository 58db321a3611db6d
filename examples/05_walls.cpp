// Example 5: grains inside walls, fixed (FIX) and flexible (FLEX).
//
// usage: 05_walls [N=32] [PRESSURE=1e-2] [SEED=1]
//
// A periodic cell has no surface; a real sample, or one voxel of a tessellation (example 6),
// has walls. granvox's walls are a mesh over the faces of a parallelepiped voxel (triangles in
// 3D, segments in 2D); a grain overlapping a facet's plane is pushed back by the scene's own
// pair law, U(1 - d/R) with d the distance of the centre from the plane and R the grain's
// radius (the paper's Eq. (2)). Each facet acts on its own: in 3D a square face is two
// triangles, so a flat face pushes twice as hard as one plane (wall_form::per_triangle, the
// paper's and the default; wall_form::per_face weighs each triangle by 1/2, one plane's worth,
// as a 2D segment is). voxel_start takes the form after the seed.
//
// With fixed walls (FIX) the vertices are held: the voxel keeps its shape. With flexible walls
// (FLEX) the vertices carry degrees of freedom with an energy of their own, springs along the
// edges and the face diagonals and hinges between facets (the paper's Eq. (3)); the paper lets
// them relax with the grains while jamming, then holds them.
//
// The same scene template serves all three boundaries: fixed_scene<D> = scene<fixed_walls<D>,
// harmonic>, flexible_scene<D> = scene<flexible_walls<D>, harmonic>, and the jamming, the
// minimisers and linear response are the ones of examples 2 and 3. What changes is what the
// boundary declares: walls remove the D translations (a grain can no longer slide the whole
// packing), so the isostatic count is D N' + 1; free vertices join the state after the grains.
// A walled packing's C is measured over the volume inside the walls; its shear anisotropy
// differs from the periodic packing's of the same grains, which is the paper's question.
//
// Damped Newton (minimize::method::newton) relaxes walled packings here: FIRE crawls along the
// soft modes that walls introduce (docs/BENCHMARKS.md).
//
// Output, for D = 2 and D = 3: one line "<D>D <quantity> <value>" per result.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <granvox/analysis/contacts.hpp>
#include <granvox/core/allocator.hpp>
#include <granvox/elastic/finite_strain.hpp>
#include <granvox/elastic/linear_response.hpp>
#include <granvox/packing/jamming.hpp>
#include <granvox/packing/tessellate.hpp>
#include <granvox/packing/voxel_start.hpp>
#include <granvox/tensor/anisotropy.hpp>

namespace {

using namespace granvox;

template <int D>
void put(const char* what, double v) {
    std::printf("%dD %-34s %.10g\n", D, what, v);
}

// A_G of the symmetric part of a stress-definition tensor, the paper's convention.
template <int D>
double shear_anisotropy(const voigt_matrix<D>& c) {
    return anisotropy<D>(voigt_matrix<D>((c + c.transpose()) / 2), convention::paper).A_G;
}

template <int D>
void run(int n, double pressure, std::uint64_t seed) {
    // 1. The voxel: a parallelepiped with the paper's triclinic angles (3D: 75, 60 and 45
    //    degrees between its edges; 2D: a rhombus of 75 degrees), of any size: voxel_start
    //    scales it to a packing fraction of 0.005 and places the grains uniformly inside.
    mat<D, double> shape;
    if constexpr (D == 2)
        shape = voxel_cell<2, double>({75.0});
    else
        shape = voxel_cell<3, double>(voxel_angles<3>(voxel_shape::triclinic));
    const Eigen::VectorXd radius = bidisperse_radii<double>(n);
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = pressure;
    prm.minimiser.which = minimize::method::newton;

    // 2. FIX: the scene by hand. cell_for_fraction scales the shape to the packing fraction;
    //    fixed_walls<D>::voxel(h) is the voxel with edge matrix h (one corner at the origin, the
    //    edges the columns of h); a scene with another potential takes the potential object as a
    //    third argument, fixed_scene<D, P>(walls, radius, P{...}). The grains start uniformly
    //    inside. Then jam exactly as in a periodic cell; walls count in the contacts.
    const mat<D, double> h = cell_for_fraction<D, double>(radius, 0.005, shape);
    fixed_scene<D> fix(fixed_walls<D>::voxel(h), radius);
    Eigen::VectorXd x = random_positions<D, double>(h, n, seed);
    const auto jf = jam(fix, x, prm);
    if (!jf.converged)
        throw std::runtime_error("FIX jamming failed: " + jf.diagnosis);
    const auto net = contact_network_of(fix, x);
    put<D>("FIX pressure / target", fix.pressure(x) / pressure);
    put<D>("FIX max force", jf.max_force);
    put<D>("FIX contacts", double(net.n_contacts));
    put<D>("FIX wall contacts", double(net.n_wall_contacts));
    put<D>("FIX isostatic contacts", double(net.isostatic_count()));
    put<D>("FIX state size / (D N)", double(fix.dof()) / (D * n));
    const auto lf = elastic::linear_response(fix, x);
    put<D>("FIX linear response ok", double(lf.ok));
    put<D>("FIX A_G", shear_anisotropy<D>(lf.C_stress));
    // The independent route of example 3, relaxing with the same Newton minimiser.
    elastic::finite_strain_params<double> fp;
    fp.gamma = 1e-6;
    fp.scheme = elastic::difference::central;
    fp.relax = prm.minimiser;
    const auto ff = elastic::finite_strain(fix, x, fp);
    put<D>("FIX C^S finite vs linear", relative_difference(ff.C_stress, lf.C_stress));

    // 3. FLEX: the same grains and seed in flexible walls. voxel_start makes the same start as
    //    step 2 (scene with the default potential, grains inside) and frees every vertex, so the
    //    state holds D coordinates per vertex after the grains and the voxel relaxes its shape
    //    while jamming; then the vertices are held where they are (hold_vertices returns the
    //    state in the new layout, grains only).
    auto [flex, y] = voxel_start<flexible_scene<D>>(radius, 0.005, shape, seed);
    put<D>("FLEX vertices in the state", double(flex.free_vertices()));
    const auto jx = jam(flex, y, prm);
    if (!jx.converged)
        throw std::runtime_error("FLEX jamming failed: " + jx.diagnosis);
    y = flex.hold_vertices(y);
    put<D>("FLEX pressure / target", flex.pressure(y) / pressure);
    put<D>("FLEX max force", jx.max_force);
    // How far the walls moved from a parallelepiped: fit_parallelepiped finds the nearest one;
    // the vertices moved almost affinely (an overall shear and dilation of the voxel).
    const auto fit = fit_parallelepiped<D, double>(flex.vertex_positions(y));
    put<D>("FLEX vertex distance from fit", fit.distance);
    put<D>("FLEX volume / FIX volume", flex.volume(y) / fix.volume(x));
    const auto lx = elastic::linear_response(flex, y);
    put<D>("FLEX linear response ok", double(lx.ok));
    put<D>("FLEX A_G", shear_anisotropy<D>(lx.C_stress));

    // 4. The same grains in a periodic cell, for comparison.
    const periodic<D> box = cube_for_fraction<D, double>(radius, 0.005);
    periodic_scene<D> pbc(box, radius);
    Eigen::VectorXd z = random_positions<D, double>(box, n, seed);
    const auto jp = jam(pbc, z, prm);
    if (!jp.converged)
        throw std::runtime_error("PBC jamming failed: " + jp.diagnosis);
    put<D>("PBC A_G", shear_anisotropy<D>(elastic::linear_response(pbc, z).C_stress));
}

} // namespace

int main(int argc, char** argv) try {
    // Newton and linear response allocate and free large buffers at every call: keep them in
    // the process rather than fault their pages in again each time (core/allocator.hpp).
    granvox::keep_freed_memory();
    const int n = argc > 1 ? std::atoi(argv[1]) : 32;
    const double p = argc > 2 ? std::atof(argv[2]) : 1e-2;
    const long seed = argc > 3 ? std::atol(argv[3]) : 1;
    if (n < 2 || n % 2 || !(p > 0) || seed < 0) {
        std::fprintf(stderr, "05_walls: N must be even and >= 2, PRESSURE > 0, SEED >= 0\n");
        return 2;
    }
    run<2>(n, p, std::uint64_t(seed));
    run<3>(n, p, std::uint64_t(seed));
} catch (const std::exception& e) {
    std::fprintf(stderr, "05_walls: %s\n", e.what());
    return 2;
}
