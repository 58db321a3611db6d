// Example 0: the README's tour of the library (README.md shows this file, checked by the test
// examples/readme). From a tensor to a jammed packing to its modulus tensor, in 2D and 3D
// from one template: the dimension is a template parameter of every type.
#include <cstdio>

#include <granvox/analysis/contacts.hpp>
#include <granvox/elastic/linear_response.hpp>
#include <granvox/packing/jamming.hpp>
#include <granvox/tensor/anisotropy.hpp>
#include <granvox/tensor/random.hpp>

template <int D>
void tour() {
    using namespace granvox;
    // The anisotropy of a cubic (2D: square) tensor, C11 = 2.3, C12 = 1.1, C44 = 0.4.
    const voigt_matrix<D> C_cubic = cubic_tensor<D, double>(2.3, 1.1, 0.4);
    const auto a = anisotropy<D>(C_cubic, convention::paper); // a.A_G, a.A_C, a.G_DC, ...

    // 64 bidisperse grains in a periodic square or cube, jammed at pressure 1e-2 (the fast
    // protocol; FIRE 2.0 to a max force of 1e-14 after every step).
    const auto r = bidisperse_radii<double>(64);
    const auto box = cube_for_fraction<D, double>(r, 0.005);
    periodic_scene<D> s(box, r); // scene<periodic<D>, harmonic>
    Eigen::VectorXd x = random_positions<D, double>(box, 64, /*seed*/ 1);
    jamming_params<double> jp;
    jp.protocol = jamming_protocol::fast;
    jp.target_pressure = 1e-2;
    const auto j = jam(s, x, jp); // x is now the jammed state
    const auto net = contact_network_of(s, x);

    // Its modulus tensor by exact linear response, and the anisotropy of that tensor.
    const auto lr = elastic::linear_response(s, x); // lr.C_stress, lr.C_energy, ...
    const voigt_matrix<D> C = (lr.C_stress + lr.C_stress.transpose()) / 2;
    const auto ap = anisotropy<D>(C, convention::paper);

    std::printf("%dD cubic tensor: A_G %.6f A_C %.6f\n", D, a.A_G, a.A_C);
    std::printf("%dD packing: jammed %d p %.6e phi %.6f max_force %.2e contacts %ld "
                "isostatic %ld rattlers %ld\n",
                D, int(j.converged), s.pressure(x), s.packing_fraction(), j.max_force,
                net.n_contacts, net.isostatic_count(), net.n_rattlers);
    std::printf("%dD moduli: C11 %.6e lr_ok %d A_G %.6f A_C %.6f\n", D, C(0, 0), int(lr.ok), ap.A_G,
                ap.A_C);
}

int main() {
    tour<2>();
    tour<3>();
}
