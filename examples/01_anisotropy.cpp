// Example 1: the anisotropy of an elastic tensor.
//
// usage: 01_anisotropy [CRYSTALS=data/crystals_2015.json.gz] [TENSORS=2000]
//
// An elastic modulus tensor C maps a strain to a stress. Written in Voigt form it is a
// D(D+1)/2 square matrix (3 x 3 in 2D, 6 x 6 in 3D; rows and columns xx, yy, xy or xx, yy, zz,
// yz, xz, xy, engineering shear strains). How anisotropic is it? The paper probes C with a unit
// shear and a unit uniaxial compression in every orientation Q of the rotation group and asks
// how much the response R(Q) = e^T C(Q) e varies:
//
//   G_DC, G_AC   mean and standard deviation of the shear response over all orientations,
//   U_DC, U_AC   the same for uniaxial compression, B_DC the response to isotropic compression,
//   A_G = G_AC / G_DC        shear anisotropy,
//   A_C = U_AC / sqrt(G_DC B_DC)   compressive anisotropy,
//
// both zero for an isotropic tensor and invariant under rotations of C. granvox evaluates the
// orientation averages in closed form (docs/ANISOTROPY.md derives them: they are invariants of
// the harmonic decomposition of C), and also by an exact quadrature over the rotation group,
// the independent route this example compares with. Two conventions exist for the shear probe:
// the paper's (a tensor shear gamma = 1) and the engineering one (gamma = 1/2); A_G does not
// depend on it, G_DC scales by 4 and A_C by 1/2.
//
// Output, for D = 2 and D = 3: one line "<D>D <quantity> <value>" per result.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <boost/random/mersenne_twister.hpp>

#include <granvox/core/clock.hpp>
#include <granvox/io/crystal_db.hpp>
#include <granvox/tensor/anisotropy.hpp>
#include <granvox/tensor/plane_strain.hpp>
#include <granvox/tensor/quadrature.hpp>
#include <granvox/tensor/random.hpp>
#include <granvox/tensor/report.hpp>

namespace {

using namespace granvox;

template <int D>
void put(const char* what, double v) {
    std::printf("%dD %-34s %.10g\n", D, what, v);
}

// The largest relative difference between two sets of measures (over G_DC ... A_C).
template <class T>
double worst(const anisotropy_measures<T>& a, const anisotropy_measures<T>& b) {
    const double x[] = {a.G_DC, a.G_AC, a.B_DC, a.U_DC, a.U_AC, a.A_G, a.A_C};
    const double y[] = {b.G_DC, b.G_AC, b.B_DC, b.U_DC, b.U_AC, b.A_G, b.A_C};
    double w = 0;
    for (int k = 0; k < 7; ++k)
        w = std::max(w, std::abs(x[k] - y[k]) / std::max(std::abs(y[k]), 1e-300));
    return w;
}

template <int D>
void run(const std::vector<io::crystal_record>& crystals, int tensors) {
    // 1. Conventions. A cubic (2D: square) tensor with C11 = 2.3, C12 = 1.1, C44 = 0.4; its
    //    shear anisotropy does not depend on the convention, G_DC and A_C do.
    const voigt_matrix<D> cubic = cubic_tensor<D, double>(2.3, 1.1, 0.4);
    const auto paper = anisotropy<D>(cubic, convention::paper);
    const auto eng = anisotropy<D>(cubic, convention::engineering);
    put<D>("cubic A_G", paper.A_G);
    put<D>("cubic A_C (paper)", paper.A_C);
    put<D>("cubic A_G engineering/paper", eng.A_G / paper.A_G);
    put<D>("cubic G_DC paper/engineering", paper.G_DC / eng.G_DC);
    put<D>("cubic A_C paper/engineering", paper.A_C / eng.A_C);

    // 2. Isotropy. With the Lame constants lambda = 1, mu = 0.6 every orientation responds alike:
    //    A_G = A_C = 0 to round-off. G_DC is then mu in the engineering convention (a unit
    //    engineering shear strain) and 4 mu in the paper's (a unit tensor shear).
    const auto iso = anisotropy<D>(isotropic_tensor<D, double>(1.0, 0.6), convention::engineering);
    put<D>("isotropic A_G", iso.A_G);
    put<D>("isotropic A_C", iso.A_C);
    put<D>("isotropic G_DC / mu (engineering)", iso.G_DC / 0.6);

    // 3. Rotation invariance: the measures of C and of C rotated by any Q agree (the probes are
    //    averaged over every orientation anyway).
    boost::random::mt19937 rng(7);
    const voigt_matrix<D> C = random_triclinic<D, double>(rng);
    mat<D, double> Q;
    if constexpr (D == 2)
        Q = rotation_2d<double>(0.7);
    else
        Q = rotation_zxz<double>(0.7, 1.1, -0.4);
    put<D>("triclinic: rotated vs original",
           worst(anisotropy<D>(rotate<D>(C, Q)), anisotropy<D>(C)));

    // 4. Closed forms against quadrature, and what each costs. The quadrature rotates C
    //    explicitly at 9 (2D) or 405 (3D) orientations; it is exact for the polynomial degree of
    //    R(Q), so the two routes differ by round-off only.
    const auto rule = haar_rule<D, double>();
    std::vector<voigt_matrix<D>> sample;
    for (int k = 0; k < tensors; ++k)
        sample.push_back(random_triclinic<D, double>(rng));
    double diff = 0, sink = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (const auto& c : sample)
        sink += anisotropy<D>(c, convention::paper).A_G;
    const double closed = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    for (const auto& c : sample)
        sink += anisotropy_by_quadrature<D>(c, convention::paper, rule).A_G;
    const double quad = seconds_since(t0);
    for (const auto& c : sample)
        diff = std::max(diff, worst(anisotropy<D>(c, convention::paper),
                                    anisotropy_by_quadrature<D>(c, convention::paper, rule)));
    put<D>("closed form vs quadrature (max)", diff);
    put<D>("quadrature / closed form time", quad / closed);
    if (!std::isfinite(sink))
        std::printf("(a non-finite measure)\n");

    // 5. When the measures mean nothing. A_G = G_AC / G_DC and A_C assume a stable tensor: with
    //    a negative eigenvalue the mean shear response G_DC can be negative, and the ratio would
    //    be negative (or huge) without meaning. Each measure carries a flag (A_G_defined: G_DC > 0;
    //    A_C_defined: G_DC > 0 and B_DC > 0; A_U_defined) and is NaN where it is false (null in
    //    JSON), beside the smallest eigenvalue that analyse() (tensor/report.hpp) reports with
    //    every measure. Packings give such tensors: near jamming in a fixed cell, and inside held
    //    walls (examples 3 and 5); `granvox moduli` flags them.
    const voigt_matrix<D> unstable = cubic_tensor<D, double>(2.3, 1.1, -0.8); // C44 < 0
    const tensor_report<double> rep = analyse<D>(unstable, convention::paper);
    put<D>("unstable: smallest eigenvalue", rep.min_eigenvalue);
    put<D>("unstable: G_DC", rep.a.G_DC);
    put<D>("unstable: A_G", rep.a.A_G);
    put<D>("unstable: A_G defined", rep.a.A_G_defined ? 1.0 : 0.0);

    // 6. A crystal from the database (de Jong et al. 2015, data/crystals_2015.json.gz): body-
    //    centred cubic iron, mp-13, and tungsten, mp-91, nearly isotropic. In 3D also the
    //    universal anisotropy index A^U from the Voigt and Reuss averages, against the value the
    //    authors computed; in 2D the crystal's xy plane (plane strain).
    for (const auto& c : crystals) {
        if (c.material_id != "mp-13" && c.material_id != "mp-91")
            continue;
        const std::string name = c.formula + " (" + c.material_id + ")";
        if constexpr (D == 3) {
            const voigt_matrix<3> Cc = (c.elastic_tensor + c.elastic_tensor.transpose()) / 2;
            const auto m = anisotropy<3>(Cc, convention::paper);
            put<D>((name + " A_G").c_str(), m.A_G);
            put<D>((name + " A_C").c_str(), m.A_C);
            put<D>((name + " A^U").c_str(), voigt_reuss_averages<3>(Cc).A_U);
            put<D>((name + " A^U database").c_str(), c.elastic_anisotropy);
        } else {
            const voigt_matrix<2> Cp =
                plane_strain_section<double>((c.elastic_tensor + c.elastic_tensor.transpose()) / 2);
            const auto m = anisotropy<2>(Cp, convention::paper);
            put<D>((name + " xy plane A_G").c_str(), m.A_G);
            put<D>((name + " xy plane A_C").c_str(), m.A_C);
        }
    }
}

} // namespace

int main(int argc, char** argv) try {
    const std::string db = argc > 1 ? argv[1] : "data/crystals_2015.json.gz";
    const int tensors = argc > 2 ? std::atoi(argv[2]) : 2000;
    if (tensors < 1) {
        std::fprintf(stderr, "01_anisotropy: TENSORS must be a positive integer\n");
        return 2;
    }
    const auto crystals = io::read_crystal_db(db); // throws io::input_error naming the file
    run<2>(crystals, tensors);
    run<3>(crystals, tensors);
} catch (const std::exception& e) {
    std::fprintf(stderr, "01_anisotropy: %s\n", e.what());
    return 2;
}
