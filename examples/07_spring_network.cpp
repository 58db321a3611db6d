// Example 7: a model that is not a packing, the periodic spring network.
//
// usage: 07_spring_network [COPIES=3] [K2=0.5]
//
// Everything the earlier examples did to packings, jamming aside, works on any scene: a scene
// is a boundary (here a periodic cell) and a list of energy terms (energy/term.hpp), each a
// value that carries its own data. A packing's terms are the pair term and, inside walls, the
// walls' own; a spring network's only term is a list of bonds, i-j through an image shift, with
// rest lengths and stiffnesses (energy/bond_term.hpp): U = sum k/2 (l - l0)^2. The model file
// model/spring_network.hpp builds such networks; nothing in the scene, the minimisers or linear
// response knows about them.
//
// We build the simple cubic (3D) or square (2D) network of lattice constant a with springs k1
// to the nearest neighbours and k2 to the next-nearest (the face diagonals). Unstressed (rest
// lengths = the lattice's lengths) and with every node a centre of inversion, it deforms
// affinely, and its modulus tensor has a closed form (docs/ELASTIC.md, "Spring networks"):
//   3D: C11 = (k1 + 2 k2) / a, C12 = C44 = k2 / a;   2D: C11 = k1 + k2, C12 = C66 = k2.
// Without the diagonals (k2 = 0) the network is floppy: each line of nodes slides along the
// others at no cost, D n^(D-1) modes less the D translations; linear response then reports
// those zero modes and flags the result instead of returning a modulus tensor.
//
// Output, for D = 2 and D = 3: one line "<D>D <quantity> <value>" per result.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <granvox/elastic/linear_response.hpp>
#include <granvox/model/spring_network.hpp>
#include <granvox/tensor/random.hpp>

template <int D>
void network(int copies, double k2) {
    using namespace granvox;
    const double a = 1.0, k1 = 1.0;

    // The rigid network: its scene, its state (the node positions), and C by linear response.
    const spring_network<D> net = cubic_network<D>(copies, a, k1, k2);
    auto s = net.scene(); // basic_scene<periodic<D>, bond_term<D>>
    const auto lr = elastic::linear_response(s, net.state());
    const voigt_matrix<D> expected =
        D == 3 ? cubic_tensor<D, double>((k1 + 2 * k2) / a, k2 / a, k2 / a)
               : cubic_tensor<D, double>(k1 + k2, k2, k2);
    std::printf("%dD nodes %ld\n", D, long(net.size()));
    std::printf("%dD bonds %zu\n", D, net.bonds.size());
    std::printf("%dD ok %d\n", D, int(lr.ok));
    std::printf("%dD C11 %.15e\n", D, lr.C_energy(0, 0));
    std::printf("%dD C12 %.15e\n", D, lr.C_energy(0, 1));
    std::printf("%dD C_shear %.15e\n", D, lr.C_energy(voigt_size<D> - 1, voigt_size<D> - 1));
    std::printf("%dD closed_form_error %.3e\n", D,
                (lr.C_energy - expected).norm() / expected.norm());

    // The floppy network: nearest neighbours only.
    const spring_network<D> floppy = cubic_network<D>(copies, a, k1);
    auto sf = floppy.scene();
    const auto lf = elastic::linear_response(sf, floppy.state());
    std::printf("%dD floppy_ok %d\n", D, int(lf.ok));
    std::printf("%dD floppy_zero_modes %ld\n", D, lf.zero_pivots);
    std::printf("%dD floppy_expected_zero_modes %ld\n", D,
                long(D * std::lround(std::pow(copies, D - 1)) - D));
}

int main(int argc, char** argv) {
    const int copies = argc > 1 ? std::atoi(argv[1]) : 3;
    const double k2 = argc > 2 ? std::atof(argv[2]) : 0.5;
    if (copies < 2 || !(k2 > 0)) {
        std::fprintf(stderr, "usage: 07_spring_network [COPIES >= 2] [K2 > 0]\n");
        return 2;
    }
    network<2>(copies, k2);
    network<3>(copies, k2);
}
