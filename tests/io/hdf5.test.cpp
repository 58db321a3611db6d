// Tests of granvox/io/hdf5.hpp: round trips of every element type, shapes, attributes, groups,
// compression, errors.
#include <granvox/io/hdf5.hpp>

#include "io_test_support.hpp"

#include <doctest/doctest.h>

#include <unistd.h>

#include <sys/wait.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace {

using granvox::io::file_mode;
using granvox::io::h5_file;
using granvox::io::input_error;
using granvox::io::test::contains;
using granvox::io::test::input_error_text;
using granvox::io::test::output_error_text;
using granvox::io::test::temp_path;

static_assert(!std::is_copy_constructible_v<h5_file> &&
              std::is_nothrow_move_constructible_v<h5_file>);
static_assert(!std::is_copy_constructible_v<granvox::io::h5_group>);
static_assert(!std::is_copy_constructible_v<granvox::io::h5_dataset>);

/// Values that exercise every bit pattern class of T: extremes, signed zero, subnormals, NaN
/// payloads.
template <class T>
std::vector<T> special_values() {
    using limits = std::numeric_limits<T>;
    std::vector<T> v = {T(0), T(1), limits::max(), limits::lowest(), limits::min()};
    if constexpr (std::is_floating_point_v<T>) {
        v.push_back(-T(0));
        v.push_back(limits::denorm_min());
        v.push_back(limits::infinity());
        v.push_back(-limits::infinity());
        v.push_back(limits::quiet_NaN());
        v.push_back(-limits::quiet_NaN());
        v.push_back(T(0.1));
        v.push_back(T(1) / T(3));
        v.push_back(limits::epsilon());
    } else {
        v.push_back(T(42));
        if constexpr (std::is_signed_v<T>) {
            v.push_back(T(-1));
        }
    }
    return v;
}

/// Bitwise equality of two arrays of T (the meaningful bytes of long double: 10 on x86-64).
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    if (a.size() != b.size()) {
        return false;
    }
    constexpr std::size_t bytes =
        std::is_same_v<T, long double>
            ? std::numeric_limits<long double>::digits == 64 ? 10 : sizeof(T)
            : sizeof(T);
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::memcmp(&a[i], &b[i], bytes) != 0) {
            return false;
        }
    }
    return true;
}

} // namespace

TEST_CASE_TEMPLATE("h5: 1D, 2D, 3D and scalar datasets round-trip bit for bit", T, double,
                   long double, float, std::int32_t, std::int64_t, std::uint8_t, std::uint64_t) {
    const temp_path path(".h5");
    const std::vector<T> values = special_values<T>();
    std::vector<T> block(2 * 3 * 4);
    for (std::size_t i = 0; i < block.size(); ++i) {
        block[i] = values[i % values.size()];
    }
    const T scalar = values[2];
    {
        h5_file file(path.path(), file_mode::create);
        file.write_dataset("one", values);
        file.write_dataset("two", block.data(), {6, 4});
        file.write_dataset("g/three", block.data(), {2, 3, 4});
        file.write_dataset("scalar", &scalar, {});
        file.write_dataset("empty", std::vector<T>{});
    }
    const h5_file file(path.path(), file_mode::read_only);
    const auto one = file.read_array<T>("one");
    CHECK(one.shape == std::vector<std::size_t>{values.size()});
    CHECK(same_bits(one.data, values));
    CHECK(same_bits(file.read_vector<T>("one"), values));

    const auto two = file.read_array<T>("two", {6, 4});
    CHECK(same_bits(two.data, block));
    const auto three = file.read_array<T>("g/three");
    CHECK(three.shape == std::vector<std::size_t>{2, 3, 4});
    CHECK(same_bits(three.data, block));

    const auto s = file.read_array<T>("scalar", {});
    CHECK(s.shape.empty());
    CHECK(same_bits(s.data, std::vector<T>{scalar}));
    const auto e = file.read_array<T>("empty", {0});
    CHECK(e.data.empty());
    CHECK(file.open_dataset("one").type_name() == granvox::io::detail::element_name<T>());
}

TEST_CASE("h5: Eigen matrices are stored row-major with their shape") {
    const temp_path path(".h5");
    Eigen::Matrix<double, 2, 3> m;
    m << 1, 2, 3, 4, 5, 6;
    Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Random();
    c(2, 3) = std::nextafter(1.0, 2.0);
    const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(5, -1, 1);
    const Eigen::RowVector3d r(7, 8, 9);
    Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> l(2, 2);
    l << 1.0L / 3, 2, 3, 4;
    {
        h5_file file(path.path(), file_mode::create);
        file.write_dataset("m", m);
        file.write_dataset("c", c);
        file.write_dataset("v", v);
        file.write_dataset("r", r);
        file.write_dataset("l", l);
        file.write_dataset("block", c.block(1, 1, 2, 3)); // an expression, not a plain matrix
    }
    const h5_file file(path.path(), file_mode::read_only);
    const auto raw = file.read_array<double>("m");
    CHECK(raw.shape == std::vector<std::size_t>{2, 3});
    CHECK(raw.data == std::vector<double>{1, 2, 3, 4, 5, 6});
    CHECK((file.read_matrix<double, 2, 3>("m") == m));
    CHECK((file.read_matrix<double>("m") == m));
    CHECK((file.read_matrix<double, 6, 6>("c") == c));
    CHECK(file.dataset_shape("v") == std::vector<std::size_t>{5});
    CHECK((file.read_matrix<double, Eigen::Dynamic, 1>("v") == v));
    CHECK((file.read_matrix<double, 5, 1>("v") == v));
    CHECK(file.dataset_shape("r") == std::vector<std::size_t>{3});
    CHECK((file.read_matrix<double, 1, 3>("r") == r));
    CHECK((file.read_matrix<long double>("l") == l));
    CHECK((file.read_matrix<double>("block") == c.block(1, 1, 2, 3)));
    CHECK(input_error_text([&] { (void)file.read_matrix<double, 3, 3>("m"); }) ==
          path.string() + ": dataset 'm' has shape [2,3], expected [3,3]");
    CHECK(input_error_text([&] { (void)file.read_matrix<double, Eigen::Dynamic, 2>("m"); }) ==
          path.string() + ": dataset 'm' has shape [2,3], expected [?,2]");
    CHECK(input_error_text([&] { (void)file.read_matrix<double>("v"); }) ==
          path.string() + ": dataset 'v' has shape [5], expected [?,?]");
    CHECK(input_error_text([&] { (void)file.read_matrix<double, 4, 1>("v"); }) ==
          path.string() + ": dataset 'v' has shape [5], expected [4]");
}

TEST_CASE("h5: attributes on files, groups and datasets") {
    const temp_path path(".h5");
    {
        h5_file file(path.path(), file_mode::create);
        file.set_attribute("version", 3);
        file.set_attribute("title", "granvox \xc3\xa9lastique");
        file.set_attribute("empty", std::string());
        auto group = file.require_group("run/0");
        group.set_attribute("pressure", 1e-3);
        group.set_attribute("big", std::numeric_limits<std::int64_t>::min());
        group.set_attribute("box", std::vector<double>{1.0, 2.0, 0.1});
        group.set_attribute("none", std::vector<double>{});
        group.set_attribute("seed", std::uint64_t{12345});
        auto dataset = group.write_dataset("x", std::vector<double>{1, 2});
        dataset.set_attribute("units", std::string_view("sigma"));
        dataset.set_attribute("units", "sigma_s"); // replaces
        dataset.set_attribute("count", std::int32_t{-7});
        CHECK_THROWS_AS(dataset.set_attribute("nul", std::string_view("a\0b", 3)),
                        std::invalid_argument);
        CHECK(contains(
            output_error_text(
                [&] { dataset.set_attribute("u", std::numeric_limits<std::uint64_t>::max()); }),
            "attribute 'u' of dataset 'run/0/x' 18446744073709551615 does not fit in int64"));
    }
    const h5_file file(path.path(), file_mode::read_only);
    CHECK(file.attribute_int64("version") == 3);
    CHECK(file.attribute_string("title") == "granvox \xc3\xa9lastique");
    CHECK(file.attribute_string("empty").empty());
    const auto group = file.open_group("run/0");
    CHECK(group.attribute_double("pressure") == 1e-3);
    CHECK(group.attribute_int64("big") == std::numeric_limits<std::int64_t>::min());
    CHECK(group.attribute_doubles("box") == std::vector<double>{1.0, 2.0, 0.1});
    CHECK(group.attribute_doubles("pressure") == std::vector<double>{1e-3});
    CHECK(group.attribute_doubles("none").empty());
    CHECK(group.attribute_int64("seed") == 12345);
    const auto dataset = file.open_dataset("run/0/x");
    CHECK(dataset.has_attribute("units"));
    CHECK_FALSE(dataset.has_attribute("missing"));
    CHECK(dataset.attribute_string("units") == "sigma_s");
    CHECK(dataset.attribute_int64("count") == -7);
    CHECK(dataset.path() == "run/0/x");
    CHECK(dataset.file_name() == path.string());

    const std::string f = path.string() + ": ";
    CHECK(input_error_text([&] { (void)dataset.attribute_double("missing"); }) ==
          f + "attribute 'missing' of dataset 'run/0/x' does not exist");
    CHECK(input_error_text([&] { (void)dataset.attribute_double("units"); }) ==
          f + "attribute 'units' of dataset 'run/0/x' has type string, expected float64");
    CHECK(input_error_text([&] { (void)group.attribute_string("pressure"); }) ==
          f + "attribute 'pressure' of group 'run/0' has type float64, expected string");
    CHECK(input_error_text([&] { (void)group.attribute_int64("pressure"); }) ==
          f + "attribute 'pressure' of group 'run/0' has type float64, expected int64");
    CHECK(input_error_text([&] { (void)group.attribute_double("box"); }) ==
          f + "attribute 'box' of group 'run/0' has shape [3], expected a scalar");
    CHECK(input_error_text([&] { (void)file.attribute_double("version"); }) ==
          f + "attribute 'version' of root group has type int64, expected float64");
}

TEST_CASE("h5: nested groups, existence queries and member lists") {
    const temp_path path(".h5");
    h5_file file(path.path(), file_mode::create);
    auto c = file.require_group("a/b/c");
    CHECK(c.path() == "a/b/c");
    CHECK(file.exists("a"));
    CHECK(file.exists("a/b/c"));
    CHECK(file.exists("/a/b"));
    CHECK(file.is_group("a/b"));
    CHECK_FALSE(file.exists("a/x/c"));
    CHECK_FALSE(file.exists("nothing/at/all"));
    CHECK_FALSE(file.is_dataset("a/b"));
    c.write_dataset("d", std::vector<float>{1.5f});
    CHECK(file.is_dataset("a/b/c/d"));
    CHECK_FALSE(file.is_group("a/b/c/d"));
    CHECK_FALSE(file.exists("a/b/c/d/e")); // below a dataset
    auto b = file.open_group("/a/b");
    CHECK(b.exists("c/d"));
    CHECK(b.require_group("c").path() == "a/b/c");
    b.write_dataset("deep/er/x",
                    std::vector<std::int32_t>{1, 2, 3}); // intermediate groups on demand
    CHECK(file.is_group("a/b/deep/er"));
    CHECK(file.open_group("a/b").member_names() == std::vector<std::string>{"c", "deep"});
    CHECK(file.member_names() == std::vector<std::string>{"a"});

    const std::string f = path.string() + ": ";
    CHECK(output_error_text([&] { (void)file.create_group("a/b"); }) == f + "'a/b' already exists");
    CHECK(input_error_text([&] { (void)file.open_group("a/q"); }) == f + "no group 'a/q'");
    CHECK(input_error_text([&] { (void)file.open_group("a/b/c/d"); }) ==
          f + "no group 'a/b/c/d' (it is a dataset)");
    CHECK(input_error_text([&] { (void)file.require_group("a/b/c/d"); }) ==
          f + "no group 'a/b/c/d' (it is a dataset)");
    CHECK(input_error_text([&] { (void)b.open_dataset("c"); }) ==
          f + "no dataset 'a/b/c' (it is a group)");
    CHECK(input_error_text([&] { (void)b.open_dataset("/zz"); }) == f + "no dataset 'zz'");
    CHECK(output_error_text([&] { b.write_dataset("c/d", std::vector<float>{2.5f}); }) ==
          f + "'a/b/c/d' already exists");

    b.remove("c/d");
    CHECK_FALSE(file.exists("a/b/c/d"));
    b.write_dataset("c/d", std::vector<float>{2.5f});
    CHECK(file.read_vector<float>("a/b/c/d") == std::vector<float>{2.5f});
    CHECK(output_error_text([&] { b.remove("c/nothing"); }) == f + "cannot remove 'a/b/c/nothing'");
}

TEST_CASE("h5: missing datasets, wrong shapes and wrong types are input errors") {
    const temp_path path(".h5");
    {
        h5_file file(path.path(), file_mode::create);
        std::vector<double> x(12);
        std::iota(x.begin(), x.end(), 0.0);
        file.write_dataset("x", x.data(), {3, 4});
        file.write_dataset("i", std::vector<std::int32_t>{1, 2});
        file.write_dataset("u", std::vector<std::uint8_t>{1, 2});
        file.write_dataset("f", std::vector<float>{0.1f, 0.2f});
        file.write_dataset("l", std::vector<long double>{0.1L});
    }
    const h5_file file(path.path(), file_mode::read_only);
    const std::string f = path.string() + ": ";
    CHECK(input_error_text([&] { (void)file.read_array<double>("y"); }) == f + "no dataset 'y'");
    CHECK(input_error_text([&] { (void)file.read_array<double>("x", {3}); }) ==
          f + "dataset 'x' has shape [3,4], expected [3]");
    CHECK(input_error_text([&] { (void)file.read_vector<double>("x"); }) ==
          f + "dataset 'x' has shape [3,4], expected [?]");
    CHECK(input_error_text([&] { (void)file.read_array<std::int64_t>("x"); }) ==
          f + "dataset 'x' has type float64, expected int64");
    CHECK(input_error_text([&] { (void)file.read_array<float>("x"); }) ==
          f + "dataset 'x' has type float64, expected float32");
    CHECK(input_error_text([&] { (void)file.read_array<double>("i"); }) ==
          f + "dataset 'i' has type int32, expected float64");
    CHECK(input_error_text([&] { (void)file.read_array<std::uint64_t>("i"); }) ==
          f + "dataset 'i' has type int32, expected uint64");
    CHECK(input_error_text([&] { (void)file.read_array<std::int32_t>("u"); }) ==
          f + "dataset 'u' has type uint8, expected int32");
    CHECK(contains(input_error_text([&] { (void)file.read_array<double>("l"); }),
                   f + "dataset 'l' has type float"));

    // Lossless widening is allowed.
    const auto widened = file.read_vector<double>("f");
    CHECK(widened == std::vector<double>{static_cast<double>(0.1f), static_cast<double>(0.2f)});
    CHECK(file.read_vector<std::int64_t>("i") == std::vector<std::int64_t>{1, 2});
    CHECK(file.read_vector<std::uint64_t>("u") == std::vector<std::uint64_t>{1, 2});
    CHECK(file.read_array<long double>("x").data.size() == 12);
}

TEST_CASE(
    "h5: missing or non-HDF5 files are input errors; failed creations and writes output errors") {
    const temp_path missing(".h5");
    CHECK(input_error_text([&] { h5_file file(missing.path(), file_mode::read_only); }) ==
          missing.string() + ": cannot open HDF5 file: no such file");
    CHECK(input_error_text([&] { h5_file file(missing.path(), file_mode::read_write); }) ==
          missing.string() + ": cannot open HDF5 file: no such file");

    const temp_path text(".h5");
    granvox::io::test::write_file(text.path(), "not an HDF5 file\n");
    CHECK(contains(input_error_text([&] { h5_file file(text.path(), file_mode::read_only); }),
                   text.string() + ": cannot open HDF5 file: not an HDF5 file"));

    const temp_path dir("-dir");
    std::filesystem::create_directory(dir.path());
    CHECK(contains(
        output_error_text([&] { h5_file file(dir.path() / "sub" / "x.h5", file_mode::create); }),
        (dir.path() / "sub" / "x.h5").string() + ": cannot create HDF5 file (HDF5: "));

    const temp_path path(".h5");
    { h5_file file(path.path(), file_mode::create); }
    h5_file file(path.path(), file_mode::read_only);
    CHECK(contains(output_error_text([&] { file.write_dataset("x", std::vector<double>{1}); }),
                   path.string() + ": cannot create dataset 'x' (HDF5: "));
    CHECK(contains(output_error_text([&] { file.set_attribute("a", 1.0); }),
                   path.string() + ": attribute 'a' of root group: cannot write"));
}

TEST_CASE("h5: read_write reopens a file and adds to it; close() and moves") {
    const temp_path path(".h5");
    {
        h5_file file(path.path(), file_mode::create);
        file.write_dataset("first", std::vector<double>{1});
        file.flush();
        file.close();
        CHECK_FALSE(file.valid());
    }
    {
        h5_file file(path.path(), file_mode::read_write);
        file.write_dataset("second", std::vector<double>{2});
        h5_file moved = std::move(file);
        CHECK_FALSE(
            file.valid()); // NOLINT(bugprone-use-after-move): the moved-from state is specified
        CHECK(moved.valid());
        moved.set_attribute("note", "added");
    }
    const h5_file file(path.path(), file_mode::read_only);
    CHECK(file.read_vector<double>("first") == std::vector<double>{1});
    CHECK(file.read_vector<double>("second") == std::vector<double>{2});
    CHECK(file.attribute_string("note") == "added");
}

/// The file's bytes, and the same bytes written back.
std::string file_bytes(const std::filesystem::path& path) {
    std::string bytes(std::filesystem::file_size(path), '\0');
    std::ifstream(path, std::ios::binary).read(bytes.data(), std::streamsize(bytes.size()));
    return bytes;
}
void put_bytes(const std::filesystem::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// What `read` returns when run in a child process on the damaged file, "refused: <message>"
/// when it throws input_error, "other: <message>" for another exception, "crashed: signal <n>"
/// when the child dies. A child because HDF5 1.10 leaks its structures of a file it refuses
/// (and reports "infinite loop closing library" at exit): that stays out of the test's process,
/// whose leak check would otherwise see the library's memory (docs/FUZZING.md).
template <class Read>
std::string in_child(Read&& read) {
    int channel[2];
    REQUIRE(::pipe(channel) == 0);
    std::fflush(nullptr);
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        ::close(channel[0]);
        std::string out;
        try {
            out = read();
        } catch (const input_error& e) {
            out = std::string("refused: ") + e.what();
        } catch (const std::exception& e) {
            out = std::string("other: ") + e.what();
        }
        for (std::size_t done = 0; done < out.size();) {
            const ssize_t n = ::write(channel[1], out.data() + done, out.size() - done);
            if (n <= 0)
                break;
            done += std::size_t(n);
        }
        ::_exit(0);
    }
    ::close(channel[1]);
    std::string out;
    char buffer[512];
    for (ssize_t n; (n = ::read(channel[0], buffer, sizeof buffer)) > 0;)
        out.append(buffer, std::size_t(n));
    ::close(channel[0]);
    int status = 0;
    ::waitpid(child, &status, 0);
    if (WIFSIGNALED(status))
        return "crashed: signal " + std::to_string(WTERMSIG(status));
    return out;
}

TEST_CASE("h5: checksums on metadata and data: a damaged file is refused, never misread") {
    const temp_path path(".h5");
    std::vector<double> x(500);
    for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] = 1234.5 + static_cast<double>(i); // a byte pattern found again below
    }
    const std::string marker = "attribute-value-marker-3f9c";
    {
        h5_file file(path.path(), file_mode::create);
        file.write_dataset("x", x);
        file.create_group("g").set_attribute("note", marker);
        for (int k = 0; k < 12; ++k) { // past 8 attributes: dense storage (fractal heap, B-tree)
            file.set_attribute("a" + std::to_string(k), std::int64_t(k));
        }
    }
    {
        const h5_file file(path.path(), file_mode::read_only);
        H5F_info2_t info;
        REQUIRE(H5Fget_info2(file.id(), &info) >= 0);
        CHECK(info.super.version >= 2); // the 1.8+ format: checksummed superblock and headers
        const auto dataset = file.open_dataset("x");
        const hid_t dcpl = H5Dget_create_plist(dataset.id());
        bool fletcher = false;
        for (int k = 0; k < H5Pget_nfilters(dcpl); ++k) {
            unsigned flags = 0;
            std::size_t n = 0;
            unsigned config = 0;
            fletcher |= H5Pget_filter2(dcpl, static_cast<unsigned>(k), &flags, &n, nullptr, 0,
                                       nullptr, &config) == H5Z_FILTER_FLETCHER32;
        }
        H5Pclose(dcpl);
        CHECK(fletcher);
        CHECK(file.read_vector<double>("x") == x);
        CHECK(file.attribute_names().size() == 12);
    }
    const std::string whole = file_bytes(path.path());
    const auto damage = [&](std::size_t at) {
        std::string bytes = whole;
        bytes[at] = static_cast<char>(bytes[at] ^ 0x10);
        put_bytes(path.path(), bytes);
    };
    SUBCASE("a changed byte in the data") {
        std::string pattern(sizeof(double), '\0');
        std::memcpy(pattern.data(), &x[200], sizeof(double));
        const std::size_t at = whole.find(pattern);
        REQUIRE(at != std::string::npos);
        damage(at + 3);
        const std::string text = in_child([&] {
            const h5_file file(path.path(), file_mode::read_only);
            (void)file.read_vector<double>("x");
            return std::string("read");
        });
        CAPTURE(text);
        CHECK(text.rfind("refused: ", 0) == 0);
        CHECK(contains(text, "Fletcher32"));
    }
    SUBCASE("a changed byte in an object header (a group's attribute)") {
        const std::size_t at = whole.find(marker);
        REQUIRE(at != std::string::npos);
        damage(at + 5);
        const std::string text = in_child([&] {
            const h5_file file(path.path(), file_mode::read_only);
            (void)file.open_group("g").attribute_string("note");
            return std::string("read");
        });
        CAPTURE(text);
        CHECK(text.rfind("refused: ", 0) == 0);
        CHECK(contains(text, "checksum"));
    }
    SUBCASE("every single changed byte of the file: refused or read back unchanged") {
        // Damage each byte in turn (a stride keeps it quick): a read either fails with an
        // input_error or returns exactly what was written (the byte was unused: padding, free
        // space). Never different numbers, never a crash.
        long refused = 0, unchanged = 0;
        for (std::size_t at = 0; at < whole.size(); at += 7) {
            damage(at);
            const std::string outcome = in_child([&] {
                const h5_file file(path.path(), file_mode::read_only);
                const bool same = file.read_vector<double>("x") == x &&
                                  file.open_group("g").attribute_string("note") == marker &&
                                  file.attribute_names().size() == 12;
                return std::string(same ? "unchanged" : "misread");
            });
            CAPTURE(at);
            CAPTURE(outcome);
            const bool was_refused = outcome.rfind("refused: ", 0) == 0;
            CHECK((was_refused || outcome == "unchanged"));
            refused += was_refused;
            unchanged += outcome == "unchanged";
        }
        MESSAGE("damaged bytes refused: " << refused << ", harmless: " << unchanged);
        CHECK(refused > unchanged);
    }
}

TEST_CASE("h5: deflate compression is lossless, chunked and smaller") {
    const temp_path plain(".h5");
    const temp_path packed(".h5");
    std::vector<double> x(200000);
    for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] = std::sin(static_cast<double>(i / 16)) * 1e3; // piecewise constant: compressible
    }
    x[12345] = std::numeric_limits<double>::quiet_NaN();
    x[54321] = -0.0;
    std::vector<std::int64_t> m(1000 * 30);
    for (std::size_t i = 0; i < m.size(); ++i) {
        m[i] = static_cast<std::int64_t>(i % 97);
    }
    {
        h5_file file(plain.path(), file_mode::create);
        file.write_dataset("x", x);
        file.write_dataset("m", m.data(), {1000, 30});
    }
    {
        h5_file file(packed.path(), file_mode::create);
        file.write_dataset("x", x, granvox::io::write_options::deflate(6));
        file.write_dataset("m", m.data(), {1000, 30},
                           granvox::io::write_options::deflate(4, {100, 30}));
        file.write_dataset("tiny", std::vector<double>{1}, granvox::io::write_options::deflate(9));
        file.write_dataset("none", std::vector<double>{},
                           granvox::io::write_options::deflate(9)); // no elements: contiguous
        const double one = 1;
        file.write_dataset("scalar", &one, {},
                           granvox::io::write_options::deflate(9)); // scalar: contiguous
        CHECK_THROWS_AS(file.write_dataset("bad", x, granvox::io::write_options::deflate(10)),
                        std::invalid_argument);
        CHECK_THROWS_AS(file.write_dataset("bad", m.data(), {1000, 30},
                                           granvox::io::write_options::deflate(1, {100})),
                        std::invalid_argument);
        CHECK_THROWS_AS(file.write_dataset("bad", m.data(), {1000, 30},
                                           granvox::io::write_options::deflate(1, {0, 30})),
                        std::invalid_argument);
        CHECK_THROWS_AS(file.write_dataset<double>("bad", nullptr, {3}), std::invalid_argument);
        CHECK_FALSE(file.exists("bad"));
    }
    CHECK(std::filesystem::file_size(packed.path()) * 4 < std::filesystem::file_size(plain.path()));
    const h5_file file(packed.path(), file_mode::read_only);
    CHECK(same_bits(file.read_vector<double>("x"), x));
    CHECK(file.read_array<std::int64_t>("m", {1000, 30}).data == m);
    CHECK(file.read_vector<double>("tiny") == std::vector<double>{1});
    CHECK(file.read_vector<double>("none").empty());

    const auto layout = [&](const char* name) {
        const auto dataset = file.open_dataset(name);
        const hid_t dcpl = H5Dget_create_plist(dataset.id());
        const H5D_layout_t result = H5Pget_layout(dcpl);
        hsize_t chunk[2] = {0, 0};
        if (result == H5D_CHUNKED) {
            H5Pget_chunk(dcpl, 2, chunk);
        }
        H5Pclose(dcpl);
        return std::pair{result, chunk[0]};
    };
    CHECK(layout("x").first == H5D_CHUNKED);
    CHECK(layout("x").second == 100000); // automatic: halved until <= 1 MiB
    CHECK(layout("m").first == H5D_CHUNKED);
    CHECK(layout("m").second == 100);
    CHECK(layout("scalar").first != H5D_CHUNKED);
    CHECK(layout("none").first != H5D_CHUNKED);
}
