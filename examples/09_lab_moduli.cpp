// Example 9: what a modulus tensor means in the lab.
//
// usage: 09_lab_moduli [CRYSTALS=data/crystals_2015.json.gz] [N=64]
//
// A_G and A_C say how anisotropic a tensor C is; an experiment sees it another way. Pull on a
// bar cut along n and you measure Young's modulus E(n) = 1 / (n n : S : n n), S = C^-1; shear it
// in the plane of n and m and you measure G(n, m); its sides shrink by Poisson's ratio nu(n, m);
// send sound along n and three waves travel, at the speeds v = sqrt(lambda / rho) of the
// eigenvalues lambda of the Christoffel matrix Gamma_ik = C_ijkl n_j n_l (rho the mass
// density). And ask which symmetry C has: its distance to the closest isotropic, cubic, ...
// tensor, with the axes turned to fit best. granvox computes each (tensor/elastic_analysis.hpp;
// docs/ANISOTROPY.md), for 2D and 3D alike.
//
// Here: a jammed packing of N grains at p N^2 ~ 1 (where the paper finds anisotropy largest),
// beside body-centred cubic iron (mp-13 of the crystal database; in 2D its xy plane), checked
// against the independent routes: the extremes of 1/E against a dense sample of directions, 1/E
// along a direction against the compliance in a frame rotated onto it, the wave speed against
// the isotropic closed form; and the time the analysis takes. Then back from the lab, the
// inverse problem the paper ends on (tensor/elastic_inversion.hpp): C fitted to the wave moduli
// measured along a few directions with 1 % noise, and to Young's and shear moduli, with how far
// A_G of the fit is from the truth.
//
// Output, for D = 2 and D = 3: one line "<D>D <quantity> <value>" per result.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <random>
#include <string>
#include <vector>

#include <boost/random/normal_distribution.hpp>

#include <granvox/core/clock.hpp>
#include <granvox/elastic/linear_response.hpp>
#include <granvox/io/crystal_db.hpp>
#include <granvox/packing/jamming.hpp>
#include <granvox/tensor/anisotropy.hpp>
#include <granvox/tensor/elastic_analysis.hpp>
#include <granvox/tensor/elastic_inversion.hpp>
#include <granvox/tensor/plane_strain.hpp>
#include <granvox/tensor/random.hpp>

namespace {

using namespace granvox;

template <int D>
void put(const std::string& what, double v) {
    std::printf("%dD %-44s %.10g\n", D, what.c_str(), v);
}

// 1. A jammed packing at p N^2 = 1 and its modulus tensor by linear response.
template <int D>
std::pair<voigt_matrix<D>, double> packing_tensor(int n) {
    const auto r = bidisperse_radii<double>(n);
    const auto box = cube_for_fraction<D, double>(r, 0.005);
    periodic_scene<D> s(box, r);
    Eigen::VectorXd x = random_positions<D, double>(box, n, /*seed*/ 3);
    jamming_params<double> jp;
    jp.protocol = jamming_protocol::fast;
    jp.target_pressure = 1.0 / (double(n) * double(n));
    const auto j = jam(s, x, jp);
    put<D>("packing jammed", j.converged ? 1 : 0);
    put<D>("packing p N^2", s.pressure(x) * n * n);
    const auto lr = elastic::linear_response(s, x);
    return {(lr.C_stress + lr.C_stress.transpose()) / 2, s.packing_fraction()};
}

template <int D>
void report(const std::string& name, const voigt_matrix<D>& C, double rho) {
    // 2. The analysis: directional extremes, wave speeds, Hill estimates, symmetry classes.
    elastic_analysis_options o;
    o.density = rho;
    auto t0 = std::chrono::steady_clock::now();
    const elastic_analysis<D> a = analyse_elasticity<D>(C, o);
    put<D>(name + " analysis ms", 1e3 * seconds_since(t0));
    const auto& x = a.directional;
    put<D>(name + " positive definite", x.positive_definite ? 1 : 0);
    put<D>(name + " E_min", x.E.min.value);
    put<D>(name + " E_max", x.E.max.value);
    put<D>(name + " E_max/E_min", x.E.ratio());
    put<D>(name + " G_max/G_min", x.G.ratio());
    put<D>(name + " nu_min", x.nu.min.value);
    put<D>(name + " nu_max", x.nu.max.value);
    put<D>(name + " v_P_max/v_P_min", a.waves.speed[0][1] / a.waves.speed[0][0]);
    put<D>(name + " v_S_min", a.waves.speed[D - 1][0]);
    for (const auto& c : a.closest)
        put<D>(name + " distance " + std::string(to_string(c.id)), c.distance);

    // 3. Independent routes, on q(n) = 1/E(n) = nn : S : nn, which stays finite where E does
    //    not. A packing near jamming is often not positive definite (docs/ANISOTROPY.md): then q
    //    changes sign over the directions, E takes every value beyond 1/q_min and 1/q_max (the
    //    analysis reports E_min = -inf, E_max = +inf) and some waves do not propagate.
    //    (a) A dense sample of directions never beats the extremes of q the search found, and
    //    comes within its own resolution of them.
    voigt_matrix<D> S;
    compliance<D, double>(C, S);
    auto q = [&](const vec<D, double>& n) { return 1 / young_modulus<D>(S, n); };
    const double q1 = q(x.E.min.n), q2 = q(x.E.max.n);
    const double q_lo = std::min(q1, q2), q_hi = std::max(q1, q2), span = q_hi - q_lo;
    double lo = 1e300, hi = -1e300;
    for (const auto& n : direction_samples<D>(D == 3 ? 20000 : 4000)) {
        lo = std::min(lo, q(n));
        hi = std::max(hi, q(n));
    }
    put<D>(name + " q_min sample - found (>= 0)", (lo - q_lo) / span);
    put<D>(name + " found - q_max sample (>= 0)", (q_hi - hi) / span);
    // (b) q along the direction found is S'_xx in a frame whose x axis is there.
    const mat<D, double> Q = frame_of<D>(x.E.max.n, perpendicular<D>(x.E.max.n));
    voigt_matrix<D> Sp;
    compliance<D, double>(rotate<D, double>(C, mat<D, double>(Q.transpose())), Sp);
    put<D>(name + " q vs rotated compliance", std::abs(Sp(0, 0) / q2 - 1));
    put<D>(name + " waves propagate", a.waves.modulus[D - 1].min.value > 0 ? 1 : 0);

    // 4. Back from the lab. Wave moduli rho v^2 of the D modes along K directions of the half
    //    sphere (K = 15, 2D 5), each with 1 % Gaussian noise: the fit (least squares on the
    //    Christoffel equation from 24 starts) gives C back; the data fix it (`determined`) and
    //    A_G comes back to about the noise.
    const int K = D == 3 ? 15 : 5;
    const std::vector<vec<D, double>> n = measurement_directions<D>(K); // v(n) = v(-n)
    std::mt19937_64 rng(7);
    boost::random::normal_distribution<double> noise(0.0, 0.01);
    wave_measurements<D> waves = wave_measurements_of<D>(C, n); // exact, then noisy
    for (auto& m : waves.moduli)
        for (double& v : m)
            v *= 1 + noise(rng);
    t0 = std::chrono::steady_clock::now();
    const elastic_fit<D> w = fit_wave_moduli<D>(waves);
    put<D>(name + " wave fit ms", 1e3 * seconds_since(t0));
    const auto truth = anisotropy<D, double>(C, convention::paper);
    auto error_of_A_G = [&](const voigt_matrix<D>& fit) {
        return std::abs(anisotropy<D, double>(fit, convention::paper).A_G / truth.A_G - 1);
    };
    put<D>(name + " wave fit determined", w.determined ? 1 : 0);
    put<D>(name + " wave fit rms residual", w.rms_residual);
    put<D>(name + " wave fit |C - C_true| / |C_true|", relative_difference(w.C, C));
    put<D>(name + " wave fit A_G relative error", error_of_A_G(w.C));
    //    The same material measured by Young's modulus along each n and the shear moduli in the
    //    planes of n and the D - 1 axes perpendicular to it, exactly: one linear fit of S.
    const elastic_fit<D> e = fit_engineering_moduli<D>(modulus_measurements_of<D>(C, n));
    put<D>(name + " E,G fit determined", e.determined ? 1 : 0);
    put<D>(name + " E,G fit |C - C_true| / |C_true|", relative_difference(e.C, C));
}

template <int D>
void run(const std::vector<io::crystal_record>& crystals, int n) {
    // 4. An isotropic solid: v_P^2 = (lambda + 2 mu) / rho in every direction, and distance 0 to
    //    every class.
    const voigt_matrix<D> iso = isotropic_tensor<D, double>(1.0, 0.6);
    const wave_extremes<D> w = wave_extremes_of<D>(iso, 2.0);
    put<D>("isotropic v_P / closed form", w.speed[0][1] / std::sqrt((1.0 + 1.2) / 2.0));

    const auto [C, phi] = packing_tensor<D>(n);
    report<D>("packing", C, /*grain density 1*/ phi);
    for (const auto& c : crystals)
        if (c.material_id == "mp-13") {
            const voigt_matrix<3> Cc = (c.elastic_tensor + c.elastic_tensor.transpose()) / 2;
            if constexpr (D == 3)
                report<3>("Fe", Cc, 7.87); // GPa and g/cm^3: speeds in km/s
            else
                report<2>("Fe xy plane", plane_strain_section<double>(Cc), 7.87);
        }
}

} // namespace

int main(int argc, char** argv) try {
    const std::string db = argc > 1 ? argv[1] : "data/crystals_2015.json.gz";
    const int n = argc > 2 ? std::atoi(argv[2]) : 64;
    if (n < 8) {
        std::fprintf(stderr, "09_lab_moduli: N must be an integer >= 8\n");
        return 2;
    }
    const auto crystals = io::read_crystal_db(db); // throws io::input_error naming the file
    run<2>(crystals, n);
    run<3>(crystals, n);
} catch (const std::exception& e) {
    std::fprintf(stderr, "09_lab_moduli: %s\n", e.what());
    return 2;
}
