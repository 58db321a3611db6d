/// @file packing.test.cpp  A packing written to HDF5 reads back bit for bit (2D, 3D, double and
/// long double), a tessellation's lattice and voxel grains too (bad ones refused); the extended
/// XYZ export holds the wrapped positions OVITO expects; a spring network (io/network.hpp) reads
/// back bit for bit and through the stored-model dispatch (io/stored_model.hpp), bad ones refused;
/// every packing boundary of the registry (model/registry.hpp) is stored by name and read back
/// as its own scene; the registry's lists and the compiled instances are registry scenes.
#include <doctest/doctest.h>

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

TEST_CASE_TEMPLATE("extended XYZ export", C, GRANVOX_DIMS) {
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
    CHECK(line.find("Properties=species:S:1:pos:R:3:radius:R:1") != std::string::npos);
    CHECK(line.find(D == 3 ? "pbc=\"T T T\"" : "pbc=\"T T F\"") != std::string::npos);
    const mat<D, double> inv = p.cell.inverse();
    for (int k = 0; k < 10; ++k) {
        std::getline(in, line);
        std::istringstream s(line);
        std::string species;
        Eigen::Vector3d r;
        double radius;
        s >> species >> r[0] >> r[1] >> r[2] >> radius;
        CHECK(species == (k % 2 ? "L" : "S"));
        CHECK(radius == p.radius[k]);
        const vec<D, double> f = inv * r.head<D>();
        CHECK(f.minCoeff() >= 0.0);
        CHECK(f.maxCoeff() < 1.0);
        // the wrapped position is an image of the stored one
        const vec<D, double> n = inv * (p.positions.col(k) - r.head<D>());
        CHECK((n - n.array().round().matrix()).norm() < 1e-12);
        if constexpr (D == 2)
            CHECK(r[2] == 0.0);
    }
    std::filesystem::remove(path);
    CHECK_THROWS_AS(io::write_extxyz("/nonexistent/dir/x.xyz", p), io::output_error);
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
