// Tests of granvox/io/crystal_db.hpp (crystal systems, the database in data/, bad inputs) and of
// granvox/io/crystal_structures.hpp (the cubic crystals' structures in data/, bad inputs).
#include <granvox/io/crystal_db.hpp>
#include <granvox/io/crystal_structures.hpp>
#include <granvox/io/matrix_lines.hpp>

#include "io_test_support.hpp"

#include <Eigen/Dense>
#include <doctest/doctest.h>

#include <limits>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace {

using granvox::io::crystal_record;
using granvox::io::crystal_system;
using granvox::io::test::contains;
using granvox::io::test::input_error_text;

/// The database shipped in the repository (data/README.md).
std::filesystem::path database_path() {
    return granvox::io::test::source_dir() / "data" / "crystals_2015.json.gz";
}

/// The database, read once per test run.
const std::vector<crystal_record>& database() {
    static const std::vector<crystal_record> records =
        granvox::io::read_crystal_db(database_path());
    return records;
}

std::map<crystal_system, int> count_systems(const std::vector<crystal_record>& records) {
    std::map<crystal_system, int> counts;
    for (const crystal_system s : granvox::io::all_crystal_systems) {
        counts[s] = 0;
    }
    for (const crystal_record& r : records) {
        ++counts[r.system()];
    }
    return counts;
}

/// Checks that do not trust the reader: C S = I, and the authors' Voigt averages and A^U follow
/// from C and S.
void check_record_consistency(const crystal_record& r) {
    INFO("record " << r.record << " " << r.material_id);
    const Eigen::Matrix<double, 6, 6>& c = r.elastic_tensor;
    const Eigen::Matrix<double, 6, 6>& s = r.compliance_tensor;
    CHECK(granvox::io::is_voigt_symmetric(c));
    CHECK((c * s - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff() < 1e-10);
    const double k_voigt = (c(0, 0) + c(1, 1) + c(2, 2) + 2 * (c(0, 1) + c(1, 2) + c(0, 2))) / 9;
    const double g_voigt = (c(0, 0) + c(1, 1) + c(2, 2) - (c(0, 1) + c(1, 2) + c(0, 2)) +
                            3 * (c(3, 3) + c(4, 4) + c(5, 5))) /
                           15;
    const double k_reuss = 1 / (s(0, 0) + s(1, 1) + s(2, 2) + 2 * (s(0, 1) + s(1, 2) + s(0, 2)));
    // The database's moduli were computed from unrounded tensors: agreement to a few 1e-4 relative.
    CHECK(std::abs(k_voigt - r.k_voigt) < 1e-3 * r.k_voigt);
    CHECK(std::abs(g_voigt - r.g_voigt) < 1e-3 * r.g_voigt);
    CHECK(std::abs(k_reuss - r.k_reuss) < 1e-3 * r.k_reuss);
    CHECK(std::abs(5 * r.g_voigt / r.g_reuss + r.k_voigt / r.k_reuss - 6 - r.elastic_anisotropy) <
          1e-3);
}

/// A minimal pandas-split document with one record; `mutate` edits it before serialisation.
template <class Mutate>
std::string one_record_json(Mutate&& mutate) {
    nlohmann::json c = nlohmann::json::array();
    for (int m = 0; m < 6; ++m) {
        nlohmann::json row = nlohmann::json::array();
        for (int k = 0; k < 6; ++k) {
            row.push_back(m == k ? 2.0 : 0.0);
        }
        c.push_back(row);
    }
    nlohmann::json s = c;
    for (auto& row : s) {
        for (auto& x : row) {
            x = x.get<double>() / 4;
        }
    }
    nlohmann::json doc = {
        {"columns",
         {"material_id", "formula", "space_group", "extra", "elastic_tensor", "compliance_tensor",
          "elastic_anisotropy", "K_Voigt", "K_Reuss", "G_Voigt", "G_Reuss"}},
        {"index", {0}},
        {"data",
         {{"mp-1",
           "X",
           225,
           {{"big", "ignored"}},
           {{"@module", "numpy"}, {"@class", "array"}, {"dtype", "float64"}, {"data", c}},
           s,
           0.0,
           1.0,
           1.0,
           1.0,
           1.0}}}};
    mutate(doc);
    return doc.dump();
}

std::string parse_error_text(const std::string& json_text) {
    return input_error_text([&] { (void)granvox::io::parse_crystal_db(json_text, "db.json"); });
}

} // namespace

TEST_CASE("crystal_system_of: boundaries of the space-group ranges") {
    CHECK(granvox::io::crystal_system_of(1) == crystal_system::triclinic);
    CHECK(granvox::io::crystal_system_of(2) == crystal_system::triclinic);
    CHECK(granvox::io::crystal_system_of(3) == crystal_system::monoclinic);
    CHECK(granvox::io::crystal_system_of(15) == crystal_system::monoclinic);
    CHECK(granvox::io::crystal_system_of(16) == crystal_system::orthorhombic);
    CHECK(granvox::io::crystal_system_of(74) == crystal_system::orthorhombic);
    CHECK(granvox::io::crystal_system_of(75) == crystal_system::tetragonal);
    CHECK(granvox::io::crystal_system_of(142) == crystal_system::tetragonal);
    CHECK(granvox::io::crystal_system_of(143) == crystal_system::trigonal);
    CHECK(granvox::io::crystal_system_of(167) == crystal_system::trigonal);
    CHECK(granvox::io::crystal_system_of(168) == crystal_system::hexagonal);
    CHECK(granvox::io::crystal_system_of(194) == crystal_system::hexagonal);
    CHECK(granvox::io::crystal_system_of(195) == crystal_system::cubic);
    CHECK(granvox::io::crystal_system_of(230) == crystal_system::cubic);
    CHECK(input_error_text([] { (void)granvox::io::crystal_system_of(0); }) ==
          "space group 0: not a space-group number (1..230)");
    CHECK_THROWS_AS((void)granvox::io::crystal_system_of(231), granvox::io::input_error);
    CHECK_THROWS_AS((void)granvox::io::crystal_system_of(-5), granvox::io::input_error);
}

TEST_CASE("crystal_system: names round-trip") {
    for (const crystal_system s : granvox::io::all_crystal_systems) {
        CHECK(granvox::io::crystal_system_from_string(granvox::io::to_string(s)) == s);
    }
    CHECK(granvox::io::to_string(crystal_system::orthorhombic) == "orthorhombic");
    CHECK(contains(input_error_text([] { (void)granvox::io::crystal_system_from_string("Cubic"); }),
                   "crystal system 'Cubic': unknown"));
}

TEST_CASE("read_crystal_db: the database in data/") {
    const auto& records = database();
    REQUIRE(records.size() == 1181);
    const auto counts = count_systems(records);
    CHECK(counts.at(crystal_system::cubic) == 452);
    CHECK(counts.at(crystal_system::hexagonal) == 239);
    CHECK(counts.at(crystal_system::trigonal) == 59);
    CHECK(counts.at(crystal_system::tetragonal) == 193);
    CHECK(counts.at(crystal_system::orthorhombic) == 193);
    CHECK(counts.at(crystal_system::monoclinic) == 45);
    CHECK(counts.at(crystal_system::triclinic) == 0);
    std::set<std::string> ids;
    int asymmetric = 0;
    for (std::size_t i = 0; i < records.size(); ++i) {
        CHECK(records[i].record == i);
        ids.insert(records[i].material_id);
        asymmetric += granvox::io::is_voigt_symmetric(records[i].elastic_tensor) ? 0 : 1;
        check_record_consistency(records[i]);
    }
    CHECK(ids.size() == 1181);
    CHECK(asymmetric == 0);
    // First record, values as printed by Python's json module from the source file.
    const crystal_record& first = records.front();
    CHECK(first.material_id == "mp-10003");
    CHECK(first.formula == "Nb4CoSi");
    CHECK(first.space_group == 124);
    CHECK(first.system() == crystal_system::tetragonal);
    CHECK(first.elastic_tensor(0, 0) == 311.33514638650246);
    CHECK(first.elastic_tensor(0, 1) == 144.45092552856926);
    CHECK(first.elastic_tensor(0, 4) == -0.110347466666666);
    CHECK(first.elastic_tensor(1, 1) == 311.3204320131957);
    CHECK(first.compliance_tensor(0, 0) == 0.004385293093993);
    CHECK(first.compliance_tensor(0, 1) == -0.0016070693558990002);
    CHECK(first.elastic_anisotropy == 0.0306879170543);
    CHECK(first.g_reuss == 96.8445345574);
    CHECK(first.g_voigt == 97.43867440129999);
    CHECK(first.k_reuss == 194.267622778);
    CHECK(first.k_voigt == 194.27014594099998);
    CHECK(records.back().material_id == "mp-21855");
    CHECK(records.back().space_group == 215);
}

TEST_CASE("read_crystal_db: plain JSON reads the same as gzip") {
    const std::string packed = granvox::io::detail::read_binary_file(database_path());
    const granvox::io::test::temp_path plain(".json");
    granvox::io::test::write_file(plain.path(), granvox::io::detail::gunzip(packed, "extract"));
    const auto a = granvox::io::read_crystal_db(database_path());
    const auto b = granvox::io::read_crystal_db(plain.path());
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        CHECK(a[i].material_id == b[i].material_id);
        CHECK(a[i].elastic_tensor == b[i].elastic_tensor);
        CHECK(a[i].compliance_tensor == b[i].compliance_tensor);
        CHECK(a[i].elastic_anisotropy == b[i].elastic_anisotropy);
    }
}

TEST_CASE("read_crystal_db: corrupt gzip is an input error naming the file") {
    const std::string packed = granvox::io::detail::read_binary_file(database_path());
    REQUIRE(packed.size() > 100);
    const granvox::io::test::temp_path truncated(".json.gz");
    granvox::io::test::write_file(truncated.path(), packed.substr(0, packed.size() / 2));
    CHECK(contains(input_error_text([&] { (void)granvox::io::read_crystal_db(truncated.path()); }),
                   truncated.string() + ": corrupt gzip"));

    std::string garbled = packed;
    for (std::size_t i = 40; i < 60; ++i) {
        garbled[i] = static_cast<char>(garbled[i] ^ 0x5a);
    }
    const granvox::io::test::temp_path damaged(".json.gz");
    granvox::io::test::write_file(damaged.path(), garbled);
    CHECK(contains(input_error_text([&] { (void)granvox::io::read_crystal_db(damaged.path()); }),
                   damaged.string() + ": corrupt gzip"));

    std::string bad_crc = packed;
    bad_crc[bad_crc.size() - 6] = static_cast<char>(bad_crc[bad_crc.size() - 6] ^ 1);
    CHECK(contains(input_error_text([&] { (void)granvox::io::parse_crystal_db(bad_crc, "x.gz"); }),
                   "x.gz: corrupt gzip"));
    CHECK(contains(parse_error_text(std::string("\x1f\x8b", 2)), "db.json: corrupt gzip"));
}

TEST_CASE("read_crystal_db: missing files are input errors") {
    const granvox::io::test::temp_path missing(".json.gz");
    CHECK(input_error_text([&] { (void)granvox::io::read_crystal_db(missing.path()); }) ==
          missing.string() + ": cannot open: no such file");
}

TEST_CASE("parse_crystal_db: invalid JSON reports the byte position") {
    CHECK(
        contains(parse_error_text("{\"columns\": [\"a\",]}"), "db.json: invalid JSON at byte 18"));
    CHECK(contains(parse_error_text(""), "db.json: invalid JSON at byte"));
    CHECK(contains(parse_error_text("{\"columns\": [], \"data\": [[NaN]]}"),
                   "db.json: invalid JSON at byte"));
    CHECK(contains(parse_error_text("[1, 2]"),
                   "db.json: expected a JSON object in pandas split layout"));
}

TEST_CASE("parse_crystal_db: a minimal document, with an ignored column and a bare-list tensor") {
    const auto records =
        granvox::io::parse_crystal_db(one_record_json([](nlohmann::json&) {}), "db.json");
    REQUIRE(records.size() == 1);
    CHECK(records[0].material_id == "mp-1");
    CHECK(records[0].elastic_tensor == 2 * Eigen::Matrix<double, 6, 6>::Identity());
    CHECK(records[0].compliance_tensor == 0.5 * Eigen::Matrix<double, 6, 6>::Identity());
    CHECK(records[0].system() == crystal_system::cubic);

    // "data" before "columns": no filtering, same result.
    const std::string reordered =
        R"({"data": [["mp-2", "Y", 1, [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],
        [0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]], [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],
        [0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]], 0, 1, 1, 1, 1, "unused"]],
        "columns": ["material_id", "formula", "space_group", "elastic_tensor", "compliance_tensor",
                    "elastic_anisotropy", "K_Voigt", "K_Reuss", "G_Voigt", "G_Reuss", "cif"]})";
    const auto r2 = granvox::io::parse_crystal_db(reordered, "db.json");
    REQUIRE(r2.size() == 1);
    CHECK(r2[0].material_id == "mp-2");
    CHECK(r2[0].system() == crystal_system::triclinic);
    CHECK(r2[0].elastic_tensor == Eigen::Matrix<double, 6, 6>::Identity());
}

TEST_CASE("parse_crystal_db: missing columns and bad fields name the column, record and material") {
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) {
              d["columns"][7] = "K_Vogt";
          })) == "db.json: field 'columns': missing column 'K_Voigt'");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) {
              d["columns"][8] = "K_Ruess";
          })) == "db.json: field 'columns': missing column 'K_Reuss'");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) { d.erase("columns"); })) ==
          "db.json: field 'columns': missing, or not a list of column names");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) { d.erase("data"); })) ==
          "db.json: field 'data': missing, or not a list of records");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) { d["data"][0].erase(3); })) ==
          "db.json: record 0: has 10 values, expected 11 (one per column)");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) { d["data"].push_back(7); })) ==
          "db.json: record 1: expected a list of values, found number");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) { d["data"][0][0] = 5; })) ==
          "db.json: record 0, field 'material_id': expected a string, found number");
    CHECK(
        parse_error_text(one_record_json([](nlohmann::json& d) { d["data"][0][2] = 231; })) ==
        "db.json: record 0 (mp-1), field 'space_group': 231 is not a space-group number (1..230)");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) { d["data"][0][2] = 12.5; })) ==
          "db.json: record 0 (mp-1), field 'space_group': expected an integer, found number");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) {
              d["data"][0][4]["data"].erase(5);
          })) == "db.json: record 0 (mp-1), field 'elastic_tensor': expected 6 rows, found 5");
    CHECK(
        parse_error_text(one_record_json([](nlohmann::json& d) { d["data"][0][5][2].erase(0); })) ==
        "db.json: record 0 (mp-1), field 'compliance_tensor': row 3 is not a list of 6 numbers");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) {
              d["data"][0][5][1][4] = "x";
          })) == "db.json: record 0 (mp-1), field 'compliance_tensor': entry (2,5) is not a number "
                 "(string)");
    CHECK(
        parse_error_text(one_record_json([](nlohmann::json& d) {
            d["data"][0][5][1][4] = std::numeric_limits<double>::infinity();
        })) ==
        "db.json: record 0 (mp-1), field 'compliance_tensor': entry (2,5) is not a number (null)");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) {
              d["data"][0][4]["dtype"] = "int64";
          })) == "db.json: record 0 (mp-1), field 'elastic_tensor': numpy array dtype is "
                 "\"int64\", expected \"float64\"");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) {
              d["data"][0][4].erase("data");
          })) == "db.json: record 0 (mp-1), field 'elastic_tensor': numpy array dict has no "
                 "\"data\" member");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) { d["data"][0][4] = "C"; })) ==
          "db.json: record 0 (mp-1), field 'elastic_tensor': expected a 6x6 nested list or numpy "
          "array dict, "
          "found string");
    CHECK(parse_error_text(one_record_json([](nlohmann::json& d) { d["data"][0][8] = nullptr; })) ==
          "db.json: record 0 (mp-1), field 'K_Reuss': expected a number, found null");
}

TEST_CASE("parse_crystal_db: numbers that overflow double are invalid JSON") {
    std::string text = one_record_json([](nlohmann::json& d) { d["data"][0][7] = 123.0; });
    const auto at = text.find("123.0");
    REQUIRE(at != std::string::npos);
    text.replace(at, 5, "1e999");
    const std::string message = parse_error_text(text);
    CHECK(contains(message, "db.json: invalid JSON"));
    CHECK(contains(message, "1e999"));
}

// --- granvox/io/crystal_structures.hpp: the cubic crystals' structures and neighbour lists ---

TEST_CASE("read_crystal_structures: the 452 cubic crystals in data/, in the database's order") {
    const auto structures = granvox::io::read_crystal_structures(
        granvox::io::test::source_dir() / "data" / "crystal_networks_2015.json.gz");
    REQUIRE(structures.size() == 452);
    std::vector<std::string> cubic;
    for (const auto& r : database())
        if (r.system() == crystal_system::cubic)
            cubic.push_back(r.material_id);
    long entries = 0, one_way = 0;
    for (std::size_t k = 0; k < structures.size(); ++k) {
        const auto& s = structures[k];
        CAPTURE(s.material_id);
        CHECK(s.material_id == cubic[k]);
        CHECK(granvox::io::crystal_system_of(s.space_group) == crystal_system::cubic);
        CHECK(s.sites() == Eigen::Index(s.species.size()));
        CHECK(!s.neighbours.empty());
        entries += long(s.neighbours.size());
        std::set<std::tuple<int, int, int, int, int>> listed;
        for (const auto& n : s.neighbours)
            listed.insert({n.i, n.j, n.image[0], n.image[1], n.image[2]});
        for (const auto& n : s.neighbours)
            one_way += listed.count({n.j, n.i, -n.image[0], -n.image[1], -n.image[2]}) ? 0 : 1;
    }
    CHECK(structures.front().material_id == "mp-10015");
    CHECK(structures.front().formula == "SiOs");
    MESSAGE("neighbour entries: " << entries << ", listed one way: " << one_way);
    CHECK(one_way > 0); // CrystalNN's lists are directed: the union and intersection differ
}

TEST_CASE("parse_crystal_structures: a minimal document, and bad fields named") {
    const std::string good = R"({"crystals": [{"material_id": "mp-1", "formula": "X",
        "space_group": 221, "lattice": [[2, 0, 0], [0, 2, 0], [0, 0, 2]], "species": ["X"],
        "frac": [[0, 0, 0]], "neighbours": [[0, 0, 1, 0, 0, 1.0], [0, 0, -1, 0, 0, 1.0]]}]})";
    const auto s = granvox::io::parse_crystal_structures(good, "good.json");
    REQUIRE(s.size() == 1);
    CHECK(s[0].lattice == 2 * Eigen::Matrix3d::Identity());
    CHECK(s[0].neighbours.size() == 2);
    CHECK(s[0].neighbours[1].image == Eigen::Vector3i(-1, 0, 0));
    CHECK(s[0].position(0, Eigen::Vector3i(1, 0, 0)) == Eigen::Vector3d(2, 0, 0));
    const auto bad = [&](const std::string& from, const std::string& to) {
        std::string text = good;
        const auto at = text.find(from);
        REQUIRE(at != std::string::npos);
        text.replace(at, from.size(), to);
        return input_error_text(
            [&] { (void)granvox::io::parse_crystal_structures(text, "bad.json"); });
    };
    CHECK(contains(bad("\"crystals\"", "\"crystal\""), "bad.json: field 'crystals'"));
    CHECK(contains(bad("221", "231"), "crystal 0 (mp-1), field 'space_group'"));
    CHECK(contains(bad("[0, 0, 2]]", "[0, 0, -2]]"), "field 'lattice': not finite with det > 0"));
    CHECK(contains(bad("\"species\": [\"X\"]", "\"species\": [\"X\", \"Y\"]"), "field 'frac'"));
    CHECK(contains(bad("[0, 0, 1, 0, 0, 1.0]", "[0, 1, 1, 0, 0, 1.0]"),
                   "entry 0 names a site outside 0..0"));
    CHECK(contains(bad("[0, 0, 1, 0, 0, 1.0]", "[0, 0, 0, 0, 0, 1.0]"),
                   "joins site 0 to itself without an image"));
    CHECK(contains(bad("[0, 0, 1, 0, 0, 1.0]", "[0, 0, 1, 0, 0, 0]"), "weight outside (0, 1]"));
    CHECK(contains(bad("[0, 0, 1, 0, 0, 1.0]", "[0, 0, 1.5, 0, 0, 1.0]"), "non-integer"));
    CHECK(contains(bad("\"neighbours\"", "\"neighbors\""), "field 'neighbours': missing"));
    CHECK(contains(bad("{\"crystals\"", "[{\"crystals\""), "invalid JSON"));
}
