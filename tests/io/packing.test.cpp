/// @file packing.test.cpp  A packing written to HDF5 reads back bit for bit (2D, 3D, double and
/// long double), a tessellation's lattice and voxel grains too (bad ones refused); the extended
/// XYZ, LAMMPS data and dump and GSD files give a periodic packing back bit for bit (a cell
/// rotated upright, walls refused, bad files named by line); a spring network (io/network.hpp)
/// reads back bit for bit and through the stored-model dispatch (io/stored_model.hpp), bad ones
/// refused; every packing boundary of the registry (model/registry.hpp) is stored by name and read
/// back as its own scene; the registry's lists and the compiled instances are registry scenes.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <tuple>
#include <type_traits>

#include <unistd.h>

#include "granvox/instances.hpp"
#include "granvox/io/network.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/io/packing_formats.hpp"
#include "granvox/io/scene_record.hpp"
#include "granvox/io/stored_model.hpp"
#include "granvox/model/registry.hpp"
#include "support/configs.hpp"

using namespace granvox;

namespace {

std::filesystem::path temp_path(const std::string& stem) {
    static int counter = 0;
    return std::filesystem::temp_directory_path() /
           (stem + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
}

template <int D, class T>
io::packing_record<D, T> random_record(int n) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-3.0, 7.0);
    io::packing_record<D, T> p;
    p.positions.resize(D, n);
    p.radius.resize(n);
    for (int k = 0; k < n; ++k) {
        for (int a = 0; a < D; ++a)
            p.positions(a, k) = T(u(rng)) / T(3); // not representable in few digits
        p.radius[k] = k % 2 ? T(0.7) : T(0.5);
    }
    p.cell = mat<D, T>::Identity() * T(4.123456789);
    p.cell(0, 1) = T(0.3) / T(7);
    p.seed = 12345678901234ull;
    p.protocol_name = "paper";
    p.protocol = {{"target_pressure", 1e-7}, {"growth", 1e-3}};
    p.results = {{"phi", 0.6412345678901234}, {"contacts", 187}};
    return p;
}

/// The message of reading packing `group` of f in D dimensions, or "no error".
template <int D>
std::string read_error(const io::h5_file& f, const std::string& group) {
    try {
        (void)io::read_packing<D, double>(f, group);
    } catch (const io::input_error& e) {
        return std::string(e.what());
    }
    return "no error";
}

} // namespace

namespace {
// The compiled instances (granvox/instances.hpp) are registry scenes, or periodic ones in long
// double (the reference scalar), and its lists by boundary and by scalar hold the same scenes.
#define GRANVOX_TEST_REGISTRY_SCENE(S)                                                             \
    static_assert(!model::boundary_name_of<S>().empty() ||                                         \
                  (!S::has_vertices && std::is_same_v<typename S::scalar, long double>));
GRANVOX_INSTANCE_SCENES(GRANVOX_TEST_REGISTRY_SCENE)
#undef GRANVOX_TEST_REGISTRY_SCENE
template <class... S>
struct scene_list {};
template <class S, class... L>
constexpr bool listed(scene_list<void, L...>*) {
    return (std::is_same_v<S, L> || ...);
}
template <class A, class B>
struct same_scenes;
template <class... A, class B>
struct same_scenes<scene_list<void, A...>, B> {
    static constexpr bool value = (listed<A>(static_cast<B*>(nullptr)) && ...);
};
#define GRANVOX_TEST_ENTRY(S) , S
using instance_scenes = scene_list<void GRANVOX_INSTANCE_SCENES(GRANVOX_TEST_ENTRY)>;
using instance_scenes_by_scalar = scene_list<void GRANVOX_INSTANCE_SCENES_DOUBLE(
    GRANVOX_TEST_ENTRY) GRANVOX_INSTANCE_SCENES_LONG_DOUBLE(GRANVOX_TEST_ENTRY)>;
#undef GRANVOX_TEST_ENTRY
static_assert(same_scenes<instance_scenes, instance_scenes_by_scalar>::value &&
              same_scenes<instance_scenes_by_scalar, instance_scenes>::value);
} // namespace

TEST_CASE_TEMPLATE("packings round-trip through HDF5 bit for bit", C, GRANVOX_DIMS_SCALARS) {
    constexpr int D = C::D;
    using T = typename C::T;
    const auto path = temp_path("granvox_packing");
    const auto p = random_record<D, T>(33);
    {
        io::h5_file f(path, io::file_mode::create);
        io::write_packing(f, "packing", p);
        io::write_packing(f, "sweep/03", p);
    }
    const io::h5_file f(path, io::file_mode::read_only);
    for (const char* g : {"packing", "sweep/03"}) {
        const auto q = io::read_packing<D, T>(f, g);
        CHECK(q.positions == p.positions);
        CHECK(q.radius == p.radius);
        CHECK(q.cell == p.cell);
        CHECK(q.seed == p.seed);
        CHECK(q.protocol_name == p.protocol_name);
        CHECK(q.protocol == p.protocol);
        CHECK(q.results == p.results);
        CHECK(q.library_version == std::string(version_string));
    }
    CHECK_THROWS_AS((io::read_packing < D == 2 ? 3 : 2, T > (f, "packing")), io::input_error);
    CHECK_THROWS_AS((io::read_packing<D, T>(f, "missing")), io::input_error);
    std::filesystem::remove(path);
}

TEST_CASE_TEMPLATE("a packing with a non-finite or non-positive entry is refused, naming it", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto path = temp_path("granvox_packing_bad");
    const auto good = random_record<D, double>(8);
    auto nan_grain = good;
    nan_grain.positions(1, 3) = std::numeric_limits<double>::quiet_NaN();
    auto inf_cell = good;
    inf_cell.cell(0, D - 1) = std::numeric_limits<double>::infinity();
    auto zero_radius = good;
    zero_radius.radius[5] = 0;
    {
        io::h5_file f(path, io::file_mode::create);
        io::write_packing(f, "good", good);
        io::write_packing(f, "nan_grain", nan_grain);
        io::write_packing(f, "inf_cell", inf_cell);
        io::write_packing(f, "zero_radius", zero_radius);
    }
    const io::h5_file f(path, io::file_mode::read_only);
    auto message = [&](const char* group) { return read_error<D>(f, group); };
    CHECK(io::read_packing<D, double>(f, "good").positions == good.positions);
    // The file's own indexing: positions are stored [grain, coordinate].
    CHECK(message("nan_grain")
              .find("packing 'nan_grain': dataset 'positions' has a non-finite "
                    "value (nan) at [3, 1]") != std::string::npos);
    CHECK(message("inf_cell")
              .find("dataset 'cell' has a non-finite value (inf) at [0, " + std::to_string(D - 1) +
                    "]") != std::string::npos);
    CHECK(message("zero_radius").find("dataset 'radius' has a non-positive value (0) at [5]") !=
          std::string::npos);
    // One grain: positions is still a 2D dataset [1, D], and the message says so.
    auto one = random_record<D, double>(1);
    one.positions(D - 1, 0) = -std::numeric_limits<double>::infinity();
    {
        io::h5_file g(path.string() + "1", io::file_mode::create);
        io::write_packing(g, "one", one);
    }
    {
        const io::h5_file g(path.string() + "1", io::file_mode::read_only);
        try {
            (void)io::read_packing<D, double>(g, "one");
            FAIL("a packing with an infinite coordinate was read");
        } catch (const io::input_error& e) {
            CHECK(std::string(e.what()).find("non-finite value (-inf) at [0, " +
                                             std::to_string(D - 1) + "]") != std::string::npos);
        }
    }
    std::filesystem::remove(path.string() + "1");
    std::filesystem::remove(path);
}

namespace {

/// The packing of `path` in format f, as a record of dimension D.
template <int D>
io::packing_record<D, double> read_as(const std::string& path, io::packing_format f) {
    return std::get<io::packing_record<D, double>>(io::read_packing_file(path, f));
}

/// The message of reading `path` in format f, or "no error".
std::string format_error(const std::string& path, io::packing_format f) {
    try {
        (void)io::read_packing_file(path, f);
    } catch (const io::input_error& e) {
        return e.what();
    }
    return "no error";
}

void write_text(const std::filesystem::path& path, const std::string& text) {
    std::ofstream(path) << text;
}

} // namespace

TEST_CASE_TEMPLATE("a periodic packing comes back bit for bit from every format of other codes", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto p = random_record<D, double>(12);
    p.radius[11] = 0.6; // three grain sizes: three atom types
    p.potential = "hertzian";
    using F = io::packing_format;
    for (const bool tilted : {false, true})
        for (const F f : {F::extxyz, F::lammps_data, F::lammps_dump, F::gsd}) {
            CAPTURE(io::packing_format_names.name(f));
            CAPTURE(tilted);
            if (tilted) { // every tilt, negative ones too: xy < 0, xz, yz (3D)
                p.cell(0, 1) = -0.37;
                if constexpr (D == 3) {
                    p.cell(0, 2) = 0.21;
                    p.cell(1, 2) = -0.13;
                }
            }
            const auto path = temp_path("granvox_format").string();
            switch (f) {
            case F::extxyz:
                io::write_extxyz(path, p);
                break;
            case F::lammps_data:
                io::write_lammps_data(path, p);
                break;
            case F::lammps_dump:
                io::write_lammps_dump(path, p);
                break;
            default:
                io::write_gsd(path, p);
                break;
            }
            const auto q = read_as<D>(path, f);
            CHECK(q.boundary == "pbc");
            CHECK(q.positions == p.positions); // bit for bit
            CHECK(q.radius == p.radius);
            if (f == F::lammps_dump) // the tilted box's bounding box: lengths to an ulp
                CHECK((q.cell - p.cell).cwiseAbs().maxCoeff() <= 4e-16 * p.cell.norm());
            else
                CHECK(q.cell == p.cell);
            // the potential where the format has a place for it (extxyz, the LAMMPS data title)
            CHECK(q.potential == (f == F::extxyz || f == F::lammps_data ? "hertzian" : "harmonic"));
            CHECK(q.protocol_name ==
                  "imported from " + std::string(io::packing_format_names.name(f)));
            std::filesystem::remove(path);
        }
}

TEST_CASE_TEMPLATE("extended XYZ: the cell, the types by size and the unwrapped positions", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto path = temp_path("granvox_xyz");
    const auto p = random_record<D, double>(10);
    io::write_extxyz(path.string(), p);
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    CHECK(line == "10");
    std::getline(in, line);
    CHECK(line.find("Lattice=\"") == 0);
    CHECK(line.find("Properties=type:S:1:pos:R:3:radius:R:1") != std::string::npos);
    CHECK(line.find(D == 3 ? "pbc=\"T T T\"" : "pbc=\"T T F\"") != std::string::npos);
    CHECK(line.find("potential=harmonic") != std::string::npos);
    for (int k = 0; k < 10; ++k) {
        std::getline(in, line);
        std::istringstream s(line);
        std::string type;
        Eigen::Vector3d r;
        double radius;
        s >> type >> r[0] >> r[1] >> r[2] >> radius;
        CHECK(type == (k % 2 ? "L" : "S"));
        CHECK(radius == p.radius[k]);
        CHECK(r.head<D>() == p.positions.col(k));
        if constexpr (D == 2)
            CHECK(r[2] == 0.0);
    }
    std::filesystem::remove(path);
    CHECK_THROWS_AS(io::write_extxyz("/nonexistent/dir/x.xyz", p), io::output_error);
}

TEST_CASE_TEMPLATE("a cell that is not upper triangular goes to LAMMPS and HOOMD rotated", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto p = random_record<D, double>(8);
    mat<D, double> rot = mat<D, double>::Identity();
    rot(0, 0) = rot(1, 1) = std::cos(0.3);
    rot(1, 0) = std::sin(0.3);
    rot(0, 1) = -std::sin(0.3);
    p.cell = rot * p.cell;
    p.positions = rot * p.positions;
    using F = io::packing_format;
    for (const F f : {F::lammps_data, F::gsd}) {
        const auto path = temp_path("granvox_rotated").string();
        if (f == F::gsd)
            io::write_gsd(path, p);
        else
            io::write_lammps_data(path, p);
        const auto q = read_as<D>(path, f);
        std::filesystem::remove(path);
        if (f == F::gsd) { // HOOMD's frame is upright; granvox's logged state gives p back
            CHECK(q.cell == p.cell);
            CHECK(q.positions == p.positions);
            continue;
        }
        // upright: a along x, b in the xy plane, a positive diagonal
        for (int a = 0; a < D; ++a) {
            CHECK(q.cell(a, a) > 0);
            for (int b = 0; b < a; ++b)
                CHECK(q.cell(a, b) == 0);
        }
        // the same lattice (its Gram matrix) and the same grains in it (fractional coordinates)
        CHECK((q.cell.transpose() * q.cell - p.cell.transpose() * p.cell).cwiseAbs().maxCoeff() <
              1e-13);
        CHECK((q.cell.inverse() * q.positions - p.cell.inverse() * p.positions)
                  .cwiseAbs()
                  .maxCoeff() < 1e-13);
    }
}

TEST_CASE_TEMPLATE("GSD: the HOOMD schema's float32 frame, and an edited frame read from it", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto p = random_record<D, double>(6);
    const auto path = temp_path("granvox_gsd").string();
    io::write_gsd(path, p);
    auto frame = io::gsd::read_file(path);
    CHECK(frame.schema == "hoomd");
    CHECK(frame.frames == 1);
    const auto pos = frame.chunks.at("particles/position").values();
    const auto image = frame.chunks.at("particles/image").values();
    const auto box = frame.chunks.at("configuration/box").values();
    CHECK(box[0] == double(float(p.cell(0, 0))));
    CHECK(box[2] == (D == 3 ? double(float(p.cell(2, 2))) : 0.0));
    CHECK(frame.chunks.at("configuration/dimensions").values()[0] == D);
    const mat<D, double> inv = p.cell.inverse();
    for (int k = 0; k < 6; ++k) {
        vec<D, double> y, n;
        for (int a = 0; a < D; ++a) {
            y[a] = pos[std::size_t(3 * k + a)];
            n[a] = image[std::size_t(3 * k + a)];
        }
        const vec<D, double> s = inv * y; // HOOMD's centred box: s in [-1/2, 1/2]
        CHECK(s.cwiseAbs().maxCoeff() <= 0.5 + 1e-6);
        CHECK((y + p.cell * n - p.positions.col(k)).cwiseAbs().maxCoeff() < 1e-5);
    }
    // Edited in float32 (as HOOMD or gsd.hoomd would write it back): the logged state no longer
    // matches it and is passed over.
    auto& chunk = frame.chunks.at("particles/position");
    float moved;
    std::memcpy(&moved, chunk.bytes.data(), sizeof moved);
    moved += 0.25f;
    std::memcpy(chunk.bytes.data(), &moved, sizeof moved);
    io::gsd::write_file(path, frame.chunks, "hoomd", (1u << 16) | 4u);
    const auto q = read_as<D>(path, io::packing_format::gsd);
    // HOOMD's box: a = (Lx, 0, 0), b = (xy Ly, Ly, 0), c = (xz Lz, yz Lz, Lz)
    const double shift = box[0] * image[0] + box[3] * box[1] * image[1] +
                         (D == 3 ? box[4] * box[2] * image[2] : 0.0);
    CHECK(std::abs(q.positions(0, 0) - (double(moved) + shift)) < 1e-12);
    CHECK(q.positions(1, 1) != p.positions(1, 1)); // float32 throughout
    CHECK(std::abs(q.positions(1, 1) - p.positions(1, 1)) < 1e-5);
    std::filesystem::remove(path);
}

TEST_CASE(
    "walls: extended XYZ shows them but does not read them back, LAMMPS and GSD refuse them") {
    auto p = random_record<3, double>(4);
    p.boundary = "fix";
    p.vertices = Eigen::Matrix3Xd::Random(3, 8);
    p.free_vertices.assign(8, 0);
    const auto path = temp_path("granvox_walls").string();
    io::write_extxyz(path, p);
    CHECK(format_error(path, io::packing_format::extxyz).find("pbc=\"F F F\"") !=
          std::string::npos);
    CHECK_THROWS_WITH_AS(io::write_lammps_data(path + ".data", p),
                         doctest::Contains("periodic packings only"), io::output_error);
    CHECK_THROWS_AS(io::write_gsd(path + ".gsd", p), io::output_error);
    CHECK_THROWS_AS(io::write_lammps_dump(path + ".dump", p), io::output_error);
    CHECK(!std::filesystem::exists(path + ".data"));
    CHECK(!std::filesystem::exists(path + ".gsd"));
    std::filesystem::remove(path);
}

TEST_CASE("other codes' files that cannot be read are refused, naming the file and the line") {
    using F = io::packing_format;
    const auto path = temp_path("granvox_bad");
    const auto error = [&](const std::string& text, F f) {
        write_text(path, text);
        return format_error(path.string(), f);
    };
    const std::string head = "title\n\n2 atoms\n0 5 xlo xhi\n0 5 ylo yhi\n0 5 zlo zhi\n\n";
    CHECK(error(head + "Atoms # sphere\n\n1 1 1 1 0 0 0\n2 1 1 1 abc 0 0\n", F::lammps_data)
              .find(":11: a coordinate is not a finite number ('abc')") != std::string::npos);
    CHECK(error(head + "Atoms # atomic\n\n1 1 0 0 0\n2 1 1 0 0\n", F::lammps_data)
              .find("atom_style 'atomic'") != std::string::npos);
    CHECK(error(head + "Atoms # sphere\n\n1 1 1 1 0 0 0\n1 1 1 1 1 0 0\n", F::lammps_data)
              .find("atom id 1 is given twice") != std::string::npos);
    CHECK(error(head + "Atoms # sphere\n\n1 1 1 1 0 0 0\n", F::lammps_data)
              .find("ends before 2 lines of Atoms") != std::string::npos);
    CHECK(error(head + "Atoms # sphere\n\n1 1 1 1 0 0 0\n2 1 -1 1 1 1 1\n", F::lammps_data)
              .find("radius that is not positive and finite") != std::string::npos);
    CHECK(error("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff pp pp\n0 1\n0 "
                "1\n0 1\nITEM: ATOMS id radius x y z\n1 0.5 0 0 0.5\n",
                F::lammps_dump)
              .find("periodic boxes (pp pp pp)") != std::string::npos);
    CHECK(error("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 "
                "1\n0 1\nITEM: ATOMS id type x y z\n1 1 0 0 0.5\n",
                F::lammps_dump)
              .find("radius (or diameter)") != std::string::npos);
    CHECK(error("2\nLattice=\"5 0 0 0 5 0 0 0 5\" Properties=species:S:1:pos:R:3\nA 0 0 0\nA 1 1 "
                "1\n",
                F::extxyz)
              .find("no column radius:R:1") != std::string::npos);
    CHECK(error("2\nProperties=species:S:1:pos:R:3:radius:R:1\nA 0 0 0 1\nA 1 1 1 1\n", F::extxyz)
              .find(":2: no Lattice") != std::string::npos);
    CHECK(error("not a GSD file at all, but long enough to hold a header? no", F::gsd)
              .find("not a GSD file") != std::string::npos);
    std::filesystem::remove(path);
    CHECK(io::packing_format_of("a.lammpstrj", "", "in_format") == F::lammps_dump);
    CHECK(io::packing_format_of("a.txt", "gsd", "in_format") == F::gsd);
    CHECK_THROWS_WITH_AS((void)io::packing_format_of("a.txt", "", "out_format"),
                         doctest::Contains("from its extension"), parameter_error);
}

TEST_CASE("LAMMPS's own files: other sections, tilts, comments, image flags, ids with gaps") {
    using F = io::packing_format;
    const auto path = temp_path("granvox_lammps").string();
    write_text(path, "LAMMPS data file via write_data, version 2 Jun 2022\n\n"
                     "3 atoms\n2 atom types\n\n"
                     "-2 2 xlo xhi\n-2.5 2.5 ylo yhi\n-3 3 zlo zhi\n0.5 -0.25 0.125 xy xz yz\n\n"
                     "Masses\n\n1 0.5236\n2 1.4368\n\n"
                     "Atoms # sphere\n\n"
                     "7 2 1.4 1 0.5 0.5 0.5 1 -1 0  # a comment\n"
                     "2 1 1.0 1 -1 -1 -1 0 0 0\n"
                     "5 1 1.0 1 1 0 2 0 0 -1\n\n"
                     "Velocities\n\n7 0 0 0\n2 0 0 0\n5 0 0 0\n");
    const auto q = read_as<3>(path, F::lammps_data);
    Eigen::Matrix3d H;
    H << 4, 0.5, -0.25, 0, 5, 0.125, 0, 0, 6;
    CHECK(q.cell == H);
    // ids 2, 5, 7 in order; unwrapped by the images; the origin (-2, -2.5, -3) taken off
    const Eigen::Vector3d lo(-2, -2.5, -3);
    CHECK(q.positions.col(0) == Eigen::Vector3d(-1, -1, -1) - lo);
    CHECK((q.positions.col(1) - (Eigen::Vector3d(1, 0, 2) - H.col(2) - lo)).norm() < 1e-15);
    CHECK(
        (q.positions.col(2) - (Eigen::Vector3d(0.5, 0.5, 0.5) + H.col(0) - H.col(1) - lo)).norm() <
        1e-15);
    CHECK(q.radius == Eigen::Vector3d(0.5, 0.5, 0.7));
    CHECK(q.potential == "harmonic");
    // a dump of x y z with images, and of scaled xs ys zs: the same grains
    const std::string head = "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS "
                             "xy xz yz pp pp pp\n-2.25 2.5 0.5\n-2.5 2.625 -0.25\n-3 3 0.125\n";
    write_text(path, head + "ITEM: ATOMS id diameter x y z ix iy iz\n4 1.4 1 0 2 0 0 -1\n");
    const auto d = read_as<3>(path, F::lammps_dump);
    CHECK((d.cell - H).norm() < 1e-15);
    CHECK((d.positions.col(0) - (Eigen::Vector3d(1, 0, 2) - H.col(2) - lo)).norm() < 1e-15);
    CHECK(d.radius[0] == 0.7);
    const Eigen::Vector3d s = H.inverse() * (Eigen::Vector3d(1, 0, 2) - lo);
    std::ostringstream scaled;
    scaled.precision(17);
    scaled << head << "ITEM: ATOMS id radius xs ys zs ix iy iz\n4 0.7 " << s[0] << ' ' << s[1]
           << ' ' << s[2] << " 0 0 -1\n";
    write_text(path, scaled.str());
    CHECK((read_as<3>(path, F::lammps_dump).positions - d.positions).norm() < 1e-14);
    std::filesystem::remove(path);
}

TEST_CASE("a potential the file names and one asked for must agree; frames are chosen") {
    auto p = random_record<2, double>(4);
    p.potential = "hertzian";
    const auto path = temp_path("granvox_potential").string();
    const auto read = [&](io::packing_format f, const io::packing_source& src) {
        return std::get<io::packing_record<2>>(io::read_packing_file(path, f, src));
    };
    io::write_extxyz(path, p);
    io::packing_source src;
    src.potential = "harmonic";
    CHECK_THROWS_WITH_AS((void)read(io::packing_format::extxyz, src),
                         doctest::Contains("names the potential 'hertzian', not potential "
                                           "'harmonic'"),
                         io::input_error);
    src.potential = "hertzian";
    CHECK(read(io::packing_format::extxyz, src).potential == "hertzian");
    // a dump names none: the one asked for, else harmonic
    io::write_lammps_dump(path, p);
    CHECK(read_as<2>(path, io::packing_format::lammps_dump).potential == "harmonic");
    CHECK(read(io::packing_format::lammps_dump, src).potential == "hertzian");
    // three frames of extended XYZ: the last by default, or the one asked for
    {
        std::string all;
        for (int k = 0; k < 3; ++k) {
            auto q = p;
            q.positions(0, 0) = k;
            io::write_extxyz(path, q);
            std::ifstream in(path);
            all += std::string(std::istreambuf_iterator<char>(in), {});
        }
        write_text(path, all);
    }
    CHECK(read_as<2>(path, io::packing_format::extxyz).positions(0, 0) == 2);
    src = {};
    src.frame = 1;
    CHECK(read(io::packing_format::extxyz, src).positions(0, 0) == 1);
    src.frame = 3;
    CHECK_THROWS_WITH_AS((void)read(io::packing_format::extxyz, src),
                         doctest::Contains("has 3 frames, frame 3 was asked for"), io::input_error);
    src.frame = -2;
    CHECK_THROWS_AS((void)read(io::packing_format::extxyz, src), parameter_error);
    std::filesystem::remove(path);
}

TEST_CASE("malformed GSD files are refused with input_error, never read out of bounds") {
    const auto p = random_record<3, double>(4);
    const auto path = temp_path("granvox_gsd_bad").string();
    io::write_gsd(path, p);
    std::vector<char> good;
    {
        std::ifstream in(path, std::ios::binary);
        good.assign(std::istreambuf_iterator<char>(in), {});
    }
    const auto corrupt = [&](std::size_t at, std::uint64_t value) {
        auto bytes = good;
        std::memcpy(bytes.data() + at, &value, sizeof value);
        std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
        return format_error(path, io::packing_format::gsd);
    };
    const std::uint64_t huge = ~std::uint64_t(0) - 40;
    CHECK(corrupt(8, huge).find("index beyond the end") != std::string::npos);  // index_at
    CHECK(corrupt(16, huge).find("index beyond the end") != std::string::npos); // entries
    CHECK(corrupt(24, huge).find("name list beyond") != std::string::npos);     // names_at
    CHECK(corrupt(32, huge).find("name list beyond") != std::string::npos);     // blocks
    // the first index entry (configuration/box): its N, its location, a box of one value, a
    // frame number beyond any file
    CHECK(corrupt(256 + 8, huge).find("larger than the file") != std::string::npos);
    CHECK(corrupt(256 + 16, huge - 1000).find("beyond the end of the file") != std::string::npos);
    CHECK(corrupt(256 + 8, 1).find("configuration/box' holds 1 values, not 6") !=
          std::string::npos);
    CHECK(corrupt(256, std::uint64_t(1) << 40).find("bad frame number") != std::string::npos);
    std::filesystem::remove(path);
}

TEST_CASE("a refused LAMMPS input leaves no file; more grain sizes than it tabulates are refused") {
    auto p = random_record<3, double>(30);
    for (int k = 0; k < 30; ++k)
        p.radius[k] = 0.5 + 0.01 * k; // 30 sizes
    const auto path = temp_path("granvox_poly").string();
    CHECK_THROWS_WITH_AS(io::write_lammps_input(path + ".in", path + ".table", path + ".data", p),
                         doctest::Contains("30 grain sizes"), io::output_error);
    CHECK(!std::filesystem::exists(path + ".in"));
    CHECK(!std::filesystem::exists(path + ".table"));
    p.potential = "lj"; // not a granvox potential: the table fails while being written
    p.radius.setConstant(0.5);
    CHECK_THROWS(io::write_lammps_input(path + ".in", path + ".table", path + ".data", p));
    CHECK(!std::filesystem::exists(path + ".table")); // the half-written table removed
    CHECK(!std::filesystem::exists(path + ".in"));
}

TEST_CASE_TEMPLATE("a tessellation's lattice and voxel grains round-trip, and bad ones are refused",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    const auto path = temp_path("granvox_packing_lattice");
    auto p = random_record<D, double>(8);
    p.boundary = "flex";
    p.vertices = Eigen::Matrix<double, D, Eigen::Dynamic>::Ones(D, 3);
    p.free_vertices = {0, 1, 0};
    p.wall_form = "per_triangle";
    p.flex_plane = "xy";
    p.shape = "cubic";
    p.facets = Eigen::Matrix<std::int64_t, Eigen::Dynamic, D>::Zero(1, D);
    p.facet_face = Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>::Zero(1);
    p.edges = Eigen::Matrix<std::int64_t, Eigen::Dynamic, 2>::Zero(1, 2);
    p.springs = Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>::Zero(1);
    p.hinges = Eigen::Matrix<std::int64_t, Eigen::Dynamic, 4>::Zero(1, 4);
    p.lattice = 2;
    p.voxel_grains.assign(std::size_t(1) << D, 0);
    p.voxel_grains[0] = 5;
    p.voxel_grains[1] = 3;
    auto short_list = p, wrong_sum = p, negative = p;
    short_list.voxel_grains.pop_back();
    wrong_sum.voxel_grains[2] = 1;
    negative.voxel_grains[1] = 4;
    negative.voxel_grains[2] = -1;
    {
        io::h5_file f(path, io::file_mode::create);
        io::write_packing(f, "good", p);
        io::write_packing(f, "short", short_list);
        io::write_packing(f, "sum", wrong_sum);
        io::write_packing(f, "negative", negative);
    }
    const io::h5_file f(path, io::file_mode::read_only);
    const auto q = io::read_packing<D, double>(f, "good");
    CHECK(q.lattice == 2);
    CHECK(q.voxel_grains == p.voxel_grains);
    for (const char* g : {"short", "sum", "negative"}) {
        CAPTURE(g);
        CHECK(read_error<D>(f, g).find("'voxel_grains' must give the grains of each of the " +
                                       std::to_string(1 << D) + " voxels") != std::string::npos);
    }
    std::filesystem::remove(path);
}

TEST_CASE_TEMPLATE("a spring network reads back bit for bit, through the stored-model dispatch", C,
                   GRANVOX_DIMS) {
    constexpr int D = C::D;
    auto net = cubic_network<D>(3, 1.1, 1.0, 0.5);
    net.nodes(0, 4) += 1.0 / 3; // a value not representable in few digits
    net.bonds[5].stiffness = 0.123456789012345;
    const auto path = temp_path("network").string() + ".h5";
    {
        io::h5_file f(path, io::file_mode::create);
        io::write_network<D>(f, "network", net);
    }
    io::h5_file f(path, io::file_mode::read_only);
    const auto back = io::read_network<D>(f, "network");
    CHECK(back.network.nodes == net.nodes);
    CHECK(back.network.cell.cell() == net.cell.cell());
    REQUIRE(back.network.bonds.size() == net.bonds.size());
    bool same = true;
    for (std::size_t b = 0; b < net.bonds.size(); ++b) {
        const auto &p = net.bonds[b], &q = back.network.bonds[b];
        same = same && p.i == q.i && p.j == q.j && p.image == q.image && p.rest == q.rest &&
               p.stiffness == q.stiffness;
    }
    CHECK(same);
    CHECK(io::stored_model_name(f, path, "network") == "spring_network");
    f.close();
    // The dispatch gives the network's scene and state: its energy is the network's own.
    auto s0 = net.scene();
    const double u0 = s0.energy(net.state());
    CHECK(u0 > 0);
    const double u = io::with_stored_model(
        path, "", D, [](auto& s, const Eigen::VectorXd& x, const auto& rec, const std::string& g) {
            CHECK(g == "network");
            CHECK(io::model_name(rec) == "spring_network");
            return double(s.energy(x));
        });
    CHECK(u == u0);
    std::filesystem::remove(path);
}

TEST_CASE("bad spring networks are refused with the group and the entry named") {
    const auto path = temp_path("bad_network").string() + ".h5";
    auto net = cubic_network<2>(2, 1.0, 1.0);
    auto write = [&](const spring_network<2>& n) {
        std::filesystem::remove(path);
        io::h5_file f(path, io::file_mode::create);
        io::write_network<2>(f, "network", n);
    };
    auto error = [&] {
        try {
            io::h5_file f(path, io::file_mode::read_only);
            (void)io::read_network<2>(f, "network");
        } catch (const io::input_error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    write(net);
    CHECK(error() == "no error");
    auto bad = net;
    bad.bonds[3].j = 4;
    write(bad);
    CHECK(error().find("bond 3 names a node outside 0 .. 3") != std::string::npos);
    bad = net;
    bad.bonds[1].rest = -1;
    write(bad);
    CHECK(error().find("bond 1 has a negative rest length") != std::string::npos);
    bad = net;
    bad.bonds[2].stiffness = 0;
    write(bad);
    CHECK(error().find("'stiffness' has a non-positive value") != std::string::npos);
    bad = net;
    bad.nodes(1, 2) = std::numeric_limits<double>::infinity();
    write(bad);
    CHECK(error().find("'positions' has a non-finite value") != std::string::npos);
    write(net);
    {
        io::h5_file f(path, io::file_mode::read_write);
        f.open_group("network").set_attribute("n_nodes", std::int64_t(5));
    }
    CHECK(error().find("attribute n_nodes 5 for 4 positions") != std::string::npos);
    std::filesystem::remove(path);
}

/// Boundary model M starts a packing, its record names M, and the reader rebuilds that very
/// scene type with the same energy.
template <int D, class M>
void check_boundary_round_trip() {
    using S = typename M::template scene<D, harmonic>;
    CAPTURE(std::string(M::name));
    static_assert(model::boundary_name_of<S>() == M::name);
    const Eigen::VectorXd radius = bidisperse_radii<double>(8);
    auto started = M::template start<D, harmonic>(radius, 0.9, model::voxel_spec<D>{}, 7);
    S& s = started.first;
    const Eigen::VectorXd& x = started.second;
    io::packing_record<D, double> rec;
    io::set_state_fields(rec, s, x);
    if constexpr (S::has_vertices) // the caller's field (workflow/boundary_setup.hpp)
        rec.flex_plane = S::boundary_type::flexible ? "xy" : "";
    CHECK(rec.boundary == M::name);
    const double u0 = double(s.energy(x));
    CHECK(u0 > 0); // overlapping grains (and walls): an energy to compare
    const auto path = temp_path("boundary").string() + ".h5";
    {
        io::h5_file f(path, io::file_mode::create);
        io::write_packing(f, "packing", rec);
    }
    const double u = io::with_stored_model(
        path, "", D, [](auto& back, const Eigen::VectorXd& y, const auto&, const std::string&) {
            if constexpr (std::is_same_v<std::decay_t<decltype(back)>, S>)
                return double(back.energy(y));
            else
                return std::nan("another scene type");
        });
    CHECK(u == u0);
    std::filesystem::remove(path);
}

TEST_CASE_TEMPLATE("every packing boundary of the registry is stored with its name and read back "
                   "as its own scene",
                   C, GRANVOX_DIMS) {
    constexpr int D = C::D;
    // The names, in registry order, and the rules a caller asks of them.
    CHECK(model::packing_boundary_names.expected() == "pbc, fix or flex");
    CHECK(!model::boundary_walled("pbc"));
    CHECK(model::boundary_walled("fix"));
    CHECK(model::boundary_walled("flex"));
    CHECK(model::boundary_has_cell_scale("pbc"));
    CHECK(!model::boundary_has_cell_scale("flex"));
    CHECK(model::boundary_takes("pbc", "hertzian"));
    CHECK(!model::boundary_takes("fix", "hertzian"));
    CHECK(model::boundary_potentials("flex") == "harmonic");
    try {
        (void)model::boundary_walled("box");
        FAIL("an unknown boundary was accepted");
    } catch (const parameter_error& e) {
        CHECK(e.spelled(cli_option) == "--boundary must be pbc, fix or flex, got 'box'");
    }
    check_boundary_round_trip<D, model::periodic_boundary>();
    check_boundary_round_trip<D, model::fixed_boundary>();
    check_boundary_round_trip<D, model::flexible_boundary>();
    static_assert(std::tuple_size_v<model::packing_boundaries> == 3, "a boundary to check here");
    // The one registry: every model, the packing boundaries among them, one model per record.
    static_assert(std::tuple_size_v<model::models> == 4, "a model to check here");
    static_assert(
        std::is_same_v<model::record_models,
                       std::tuple<model::periodic_boundary, model::spring_network_model>>);
    CHECK(io::stored_model_names() == "packing, spring_network");
}
