// Example 8: a packing taken to the field's other codes and brought back.
//
// usage: 08_other_codes DIR [N=64] [PRESSURE=1e-2] [SEED=1]
//
// A granular physicist shears a packing in LAMMPS, runs it in HOOMD-blue, looks at it in OVITO or
// handles it with ASE. io/packing_formats.hpp writes and reads a packing record in each of their
// formats (docs/FORMAT.md, "Other codes' formats"): a LAMMPS data file (atom_style sphere, grain
// sizes as atom types) with the input script and the pair table of granvox's contact law beside
// it, one LAMMPS dump frame, one GSD frame (HOOMD's float32 schema, granvox's float64 state
// logged beside it) and extended XYZ. Each gives the packing back bit for bit; a packing that
// comes back the same has the same energy, pressure and modulus tensor, which we check from the
// scene itself rather than trust.
//
// Then a configuration that did not come from granvox: we write a LAMMPS data file by hand, as
// LAMMPS's `write_data` would for grains in a box of origin -L/2 with image flags, read it, and
// find the grains where LAMMPS would have them.
//
// Output, for D = 2 and D = 3: one line "<D>D <quantity> <value>" per result; the files stay in
// DIR (`cd DIR && lmp -in packing_3d.in` runs the 3D packing in LAMMPS).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <granvox/io/packing_formats.hpp>
#include <granvox/io/scene_record.hpp>
#include <granvox/packing/jamming.hpp>

namespace {

using namespace granvox;

template <int D>
void put(const char* what, double v) {
    std::printf("%dD %-32s %.10g\n", D, what, v);
}

template <int D>
void run(const std::string& dir, int n, double pressure, std::uint64_t seed) {
    // 1. A jammed packing, as in example 2, and its record.
    const Eigen::VectorXd radius = bidisperse_radii<double>(n);
    const periodic<D> box = cube_for_fraction<D, double>(radius, 0.005);
    periodic_scene<D> scene(box, radius);
    Eigen::VectorXd x = random_positions<D, double>(box, n, seed);
    jamming_params<double> prm;
    prm.protocol = jamming_protocol::fast;
    prm.target_pressure = pressure;
    if (!jam(scene, x, prm).converged)
        throw std::runtime_error("jamming failed");
    const io::packing_record<D> rec = io::record_of(scene, x);
    const double energy = scene.energy(x), p = scene.pressure(x);
    put<D>("energy", energy);
    put<D>("pressure", p);

    // 2. Out to every format and back. The LAMMPS data file gets its input script and pair
    //    table (one table per pair of grain sizes: U(1 - r/sigma_ij) in 10^4 rows).
    const std::string stem = dir + "/packing_" + std::to_string(D) + "d";
    io::write_lammps_data(stem + ".data", rec);
    io::write_lammps_input(stem + ".in", stem + ".table", stem + ".data", rec);
    io::write_lammps_dump(stem + ".dump", rec);
    io::write_gsd(stem + ".gsd", rec);
    io::write_extxyz(stem + ".xyz", rec);
    using F = io::packing_format;
    for (const auto& [f, ext] : {std::pair{F::lammps_data, ".data"},
                                 {F::lammps_dump, ".dump"},
                                 {F::gsd, ".gsd"},
                                 {F::extxyz, ".xyz"}}) {
        // read_packing_file returns a record of either dimension (a std::variant): the file
        // says which; here we know it.
        const auto back = std::get<io::packing_record<D>>(io::read_packing_file(stem + ext, f));
        const bool same =
            back.positions == rec.positions && back.radius == rec.radius && back.cell == rec.cell;
        // The scene of what came back: the same numbers, not just the same file contents.
        periodic_scene<D> s(periodic<D>(back.cell), back.radius);
        const Eigen::VectorXd y = io::grain_state(back);
        const std::string name(io::packing_format_names.name(f));
        put<D>((name + " identical").c_str(), double(same));
        put<D>((name + " energy difference").c_str(), std::abs(s.energy(y) - energy));
        put<D>((name + " pressure difference").c_str(), std::abs(s.pressure(y) - p));
    }

    // 3. A LAMMPS data file of LAMMPS's own habits: the box from -L/2, every grain wrapped into
    //    it with image flags (ix iy iz), ids in reverse order. Reading it unwraps the grains
    //    (x + ix a + ...), takes the box's origin off and puts them in id order: our first two
    //    grains where they were, to round-off, although the file had them shifted by -L/2 and
    //    one of them an image away.
    const double L = rec.cell(0, 0);
    {
        std::ofstream out(stem + "_lammps.data");
        out.precision(17);
        out << "LAMMPS data file via write_data\n\n2 atoms\n2 atom types\n\n";
        for (const char* a : {"x", "y", "z"})
            out << -L / 2 << ' ' << L / 2 << ' ' << a << "lo " << a << "hi\n";
        out << "\nAtoms # sphere\n\n";
        for (int k = 1; k >= 0; --k) {
            out << k + 1 << ' ' << k + 1 << ' ' << 2 * rec.radius[k] << " 1";
            for (int a = 0; a < 3; ++a)
                out << ' '
                    << (a < D ? rec.positions(a, k) - L / 2 - (k == 1 && a == 0 ? L : 0) : 0.0);
            out << (k == 1 ? " 1 0 0\n" : " 0 0 0\n");
        }
    }
    const auto theirs = std::get<io::packing_record<D>>(
        io::read_packing_file(stem + "_lammps.data", F::lammps_data));
    double off = 0;
    for (int k = 0; k < 2; ++k)
        off = std::max(off, (theirs.positions.col(k) - rec.positions.col(k)).cwiseAbs().maxCoeff());
    put<D>("LAMMPS habits: grains", double(theirs.radius.size()));
    put<D>("LAMMPS habits: largest offset", off);
    put<D>("LAMMPS habits: protocol is imported",
           double(theirs.protocol_name == "imported from lammps-data"));
}

} // namespace

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(stderr, "usage: 08_other_codes DIR [N=64] [PRESSURE=1e-2] [SEED=1]\n");
        return 2;
    }
    const std::string dir = argv[1];
    const int n = argc > 2 ? std::atoi(argv[2]) : 64;
    const double p = argc > 3 ? std::atof(argv[3]) : 1e-2;
    const long seed = argc > 4 ? std::atol(argv[4]) : 1;
    if (n < 2 || n % 2 || !(p > 0) || seed < 0) {
        std::fprintf(stderr, "08_other_codes: N must be even and >= 2, PRESSURE > 0, SEED >= 0\n");
        return 2;
    }
    run<2>(dir, n, p, std::uint64_t(seed));
    run<3>(dir, n, p, std::uint64_t(seed));
} catch (const std::exception& e) {
    std::fprintf(stderr, "08_other_codes: %s\n", e.what());
    return 2;
}
