// Example 10: networks under pressure, and the paper's crystal spring networks (Appendix D).
//
// usage: 10_crystal_networks [STRUCTURES=data/crystal_networks_2015.json.gz] [ID=mp-101]
//                            [PRESSURE=1e-3]
//
// Part 1, 2D and 3D from one template: a spring network (example 7) at a target pressure. A
// packing reaches its pressure by minimising the enthalpy H = U + p V over its grains and the
// scale of its cell (packing/enthalpy.hpp); the same objective serves any scene without
// vertices, since the derivative of U along a dilation is the trace of dU/dF, which every term
// gives. We compress the triangular (2D) and the fcc (3D) network, unstressed as built, to the
// pressure and compare the measured pressure with the target; the moduli move by O(p).
//
// Part 2, 3D: a crystal of the DFT database as a spring network. workflow/crystal_networks.hpp
// takes the unit cell and CrystalNN's bonds from the structures file (data/README.md), replicates
// it into 2x2x2 cells, puts a spring U = eps/2 (1 - r/r0)^2 on every bond and measures C at p = 0
// and at the pressure; the DFT tensor of the same crystal comes from data/crystals_2015.json.gz.
// Ir is fcc with 12 bonds a site, so its network's C is the fcc closed form C11 = 2k/a,
// C12 = C44 = k/a (k = 1, a = sqrt 2 in units of the bond length).
//
// Output: one line "<D>D <quantity> <value>" per result (part 2's are 3D).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <granvox/elastic/linear_response.hpp>
#include <granvox/io/crystal_db.hpp>
#include <granvox/model/spring_network.hpp>
#include <granvox/packing/enthalpy.hpp>
#include <granvox/tensor/random.hpp>
#include <granvox/workflow/crystal_networks.hpp>

template <int D>
void compress(double pressure) {
    using namespace granvox;
    // triangular (2D) or fcc (3D), spacing 1, k = 1: unstressed, p = 0 exactly
    spring_network<D> net;
    if constexpr (D == 2)
        net = triangular_network<double>(4, 1.0, 1.0);
    else
        net = fcc_network<double>(2, std::sqrt(2.0), 1.0);
    auto s = net.scene();
    Eigen::VectorXd x = net.state();
    const double v0 = s.volume();
    const auto before = elastic::linear_response(s, x);
    // H = U + p V over the nodes and the cell's scale, FIRE 2.0 to max force 1e-14
    const auto r = relax_enthalpy(s, x, pressure, minimize::relaxer(minimize::choice<double>{}));
    const auto after = elastic::linear_response(s, x);
    std::printf("%dD converged %d\n", D, int(r.converged()));
    std::printf("%dD pressure %.12e\n", D, s.pressure(x));
    std::printf("%dD volume_strain %.6e\n", D, s.volume() / v0 - 1);
    std::printf("%dD C11_before %.12e\n", D, before.C_stress(0, 0));
    std::printf("%dD C11_after %.12e\n", D, after.C_stress(0, 0));
}

int main(int argc, char** argv) {
    using namespace granvox;
    const std::string structures = argc > 1 ? argv[1] : "data/crystal_networks_2015.json.gz";
    const std::string id = argc > 2 ? argv[2] : "mp-101";
    const double pressure = argc > 3 ? std::atof(argv[3]) : 1e-3;
    if (!(pressure > 0)) {
        std::fprintf(stderr, "10_crystal_networks: PRESSURE must be > 0\n");
        return 2;
    }
    compress<2>(pressure);
    compress<3>(pressure);

    try {
        // Part 2: the crystal's network at p = 0 and at the pressure.
        const auto crystals = io::read_crystal_structures(structures);
        const io::crystal_structure* c = nullptr;
        for (const auto& k : crystals)
            if (k.material_id == id)
                c = &k;
        if (!c) {
            std::fprintf(stderr, "10_crystal_networks: %s holds no crystal %s\n",
                         structures.c_str(), id.c_str());
            return 2;
        }
        workflow::crystal_network_params prm; // 2x2x2, union of the lists, k = eps/r0^2
        prm.pressures = {0, pressure};
        const auto r = workflow::measure_crystal_network(*c, prm);
        std::printf("3D crystal %s %s 1\n", r.material_id.c_str(), r.formula.c_str());
        std::printf("3D crystal nodes %ld\n3D crystal bonds %ld\n", r.nodes, r.bonds);
        std::printf("3D crystal maxwell_excess %ld\n", r.maxwell_excess);
        std::printf("3D crystal rigid %d\n", int(r.verdict() == "rigid"));
        std::printf("3D crystal length_unit_angstrom %.6f\n", r.length_unit);
        const char* when[] = {"p0", "p"};
        for (int q = 0; q < 2; ++q) {
            const auto& st = r.at[std::size_t(q)];
            std::printf("3D crystal %s pressure %.12e\n", when[q], st.pressure);
            std::printf("3D crystal %s A_G %.12f\n", when[q], st.report.a.A_G);
            std::printf("3D crystal %s A_C %.12f\n", when[q], st.report.a.A_C);
            std::printf("3D crystal %s affine A_G %.12f\n", when[q], st.report_affine.a.A_G);
        }
        const double a = std::sqrt(2.0);
        const voigt_matrix<3> fcc = cubic_tensor<3, double>(2 / a, 1 / a, 1 / a);
        std::printf("3D crystal fcc_closed_form_error %.3e\n",
                    (r.at[0].C - fcc).norm() / fcc.norm());
        // the same crystal's DFT tensor, for comparison (the paper's Fig. 2a)
        const std::string db =
            structures.substr(0, structures.find_last_of('/') + 1) + "crystals_2015.json.gz";
        for (const auto& rec : io::read_crystal_db(db))
            if (rec.material_id == id) {
                const auto d = analyse<3, double>(rec.elastic_tensor, convention::paper);
                std::printf("3D dft A_G %.12f\n3D dft A_C %.12f\n", d.a.A_G, d.a.A_C);
            }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "10_crystal_networks: %s\n", e.what());
        return 2;
    }
    return 0;
}
