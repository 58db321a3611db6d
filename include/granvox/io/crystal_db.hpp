/// @file crystal_db.hpp  Reader of the de Jong et al. 2015 DFT elastic-tensor database (pandas
/// "split" JSON, gzip or plain).
#pragma once

#include "granvox/io/error.hpp"

#include <Eigen/Core>
#include <boost/iostreams/copy.hpp>
#include <boost/iostreams/device/array.hpp>
#include <boost/iostreams/device/back_inserter.hpp>
#include <boost/iostreams/filter/gzip.hpp>
#include <boost/iostreams/filtering_stream.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace granvox::io {

/// The seven crystal systems, in increasing order of symmetry (and of space-group number).
enum class crystal_system {
    triclinic,
    monoclinic,
    orthorhombic,
    tetragonal,
    trigonal,
    hexagonal,
    cubic
};

/// Every crystal system, in enum order (for loops and tables).
inline constexpr std::array<crystal_system, 7> all_crystal_systems = {
    crystal_system::triclinic,  crystal_system::monoclinic, crystal_system::orthorhombic,
    crystal_system::tetragonal, crystal_system::trigonal,   crystal_system::hexagonal,
    crystal_system::cubic};

/// The crystal system of an international space-group number: 1-2 triclinic, 3-15 monoclinic,
/// 16-74 orthorhombic, 75-142 tetragonal, 143-167 trigonal, 168-194 hexagonal, 195-230 cubic.
/// Throws input_error "space group <n>: not a space-group number (1..230)" outside 1..230.
[[nodiscard]] inline crystal_system crystal_system_of(int space_group) {
    if (space_group < 1 || space_group > 230) {
        throw input_error("space group " + std::to_string(space_group),
                          "not a space-group number (1..230)");
    }
    if (space_group <= 2) {
        return crystal_system::triclinic;
    }
    if (space_group <= 15) {
        return crystal_system::monoclinic;
    }
    if (space_group <= 74) {
        return crystal_system::orthorhombic;
    }
    if (space_group <= 142) {
        return crystal_system::tetragonal;
    }
    if (space_group <= 167) {
        return crystal_system::trigonal;
    }
    if (space_group <= 194) {
        return crystal_system::hexagonal;
    }
    return crystal_system::cubic;
}

/// The lower-case English name of a crystal system ("triclinic", ..., "cubic").
[[nodiscard]] constexpr std::string_view to_string(crystal_system system) noexcept {
    switch (system) {
    case crystal_system::triclinic:
        return "triclinic";
    case crystal_system::monoclinic:
        return "monoclinic";
    case crystal_system::orthorhombic:
        return "orthorhombic";
    case crystal_system::tetragonal:
        return "tetragonal";
    case crystal_system::trigonal:
        return "trigonal";
    case crystal_system::hexagonal:
        return "hexagonal";
    case crystal_system::cubic:
        return "cubic";
    }
    return "unknown";
}

/// The crystal system named `name` (exactly as to_string spells it).
/// Throws input_error "crystal system '<name>': unknown (expected one of triclinic, ..., cubic)".
[[nodiscard]] inline crystal_system crystal_system_from_string(std::string_view name) {
    for (const crystal_system system : all_crystal_systems) {
        if (to_string(system) == name) {
            return system;
        }
    }
    throw input_error(
        "crystal system '" + std::string(name) + "'",
        "unknown (expected one of triclinic, monoclinic, orthorhombic, tetragonal, trigonal, "
        "hexagonal, cubic)");
}

/// One crystal of the database: identifiers, the DFT stiffness and compliance, and the authors'
/// averages.
///
/// Invariants (checked by the reader): both tensors are 6x6 and finite, in Voigt order xx, yy, zz,
/// yz, xz, xy, as stored (not symmetrised); space_group is in 1..230; the scalars are finite.
/// Column names map to members as K_Voigt -> k_voigt, K_Reuss -> k_reuss, G_Voigt -> g_voigt,
/// G_Reuss -> g_reuss; all other members carry their column's name.
struct crystal_record {
    std::size_t record = 0;  ///< 0-based position of the row in the file's "data" array
    std::string material_id; ///< Materials Project id, e.g. "mp-10003"
    std::string formula;     ///< reduced chemical formula, e.g. "Nb4CoSi"
    int space_group = 0;     ///< international space-group number, 1..230
    Eigen::Matrix<double, 6, 6> elastic_tensor =
        Eigen::Matrix<double, 6, 6>::Zero(); ///< C, GPa, IEEE frame
    Eigen::Matrix<double, 6, 6> compliance_tensor =
        Eigen::Matrix<double, 6, 6>::Zero(); ///< S, 1/GPa
    double elastic_anisotropy =
        0; ///< universal index A^U = 5 G_V/G_R + K_V/K_R - 6, as computed by the authors
    double k_voigt = 0; ///< Voigt bulk modulus, GPa
    double k_reuss = 0; ///< Reuss bulk modulus, GPa
    double g_voigt = 0; ///< Voigt shear modulus, GPa
    double g_reuss = 0; ///< Reuss shear modulus, GPa

    /// The crystal system of space_group.
    [[nodiscard]] crystal_system system() const { return crystal_system_of(space_group); }
};

/// Parses the database from its file contents `bytes` (gzip when they start with 1f 8b, else JSON).
///
/// The JSON must be pandas "split" layout {"columns": [...], "data": [[...], ...]} ("index" is
/// ignored); columns are found by name, extra columns are ignored, and a tensor cell is either a
/// numpy dict {"@module": "numpy", "@class": "array", "dtype": "float64", "data": [[...]]} or a
/// bare nested list. Records are returned in file order. Throws input_error naming `source_name`
/// and: "corrupt gzip" for a damaged or truncated gzip stream; "invalid JSON at byte <n>" for a
/// syntax error ("invalid JSON" for a number beyond the range of double); "field 'columns'" and the
/// missing column; "record <i>" for a row of the wrong length; "record <i> (<material_id>), field
/// '<column>'" for a value of the wrong type, a tensor that is not 6x6 or not finite, a non-finite
/// scalar, or a space group outside 1..230. Symmetry of the tensors is not checked (see
/// is_voigt_symmetric in matrix_lines.hpp). Reading the full file peaks near 16 MB of memory.
[[nodiscard]] std::vector<crystal_record> parse_crystal_db(std::string_view bytes,
                                                           std::string_view source_name);

/// Reads the database file at `path` (gzip or plain JSON) with parse_crystal_db.
/// Throws input_error "<path>: cannot open: ..." when the file is missing or unreadable, else as
/// parse_crystal_db. The full file (1.1 MB gzip, 7.5 MB JSON) takes about 0.2 s at -O2.
[[nodiscard]] std::vector<crystal_record> read_crystal_db(const std::filesystem::path& path);

namespace detail {

/// The whole content of the file at `path`; input_error naming the path when it cannot be read.
inline std::string read_binary_file(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) {
        throw input_error(name, "cannot open: no such file");
    }
    if (std::filesystem::is_directory(status)) {
        throw input_error(name, "cannot open: is a directory");
    }
    std::ifstream in(path, std::ios::in | std::ios::binary);
    if (!in.is_open()) {
        throw input_error(name, "cannot open for reading (permission denied or I/O error)");
    }
    std::string bytes;
    char buffer[1 << 16];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
        bytes.append(buffer, static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad()) {
        throw input_error(name, "read error");
    }
    return bytes;
}

/// Whether `bytes` start with the gzip magic number 1f 8b.
constexpr bool is_gzip(std::string_view bytes) noexcept {
    return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
           static_cast<unsigned char>(bytes[1]) == 0x8b;
}

/// The decompressed content of the gzip stream `bytes`; input_error "corrupt gzip" when it is
/// damaged.
inline std::string gunzip(std::string_view bytes, std::string_view source_name) {
    namespace bio = boost::iostreams;
    constexpr std::streamsize buffer_size = std::streamsize{1}
                                            << 16; // boost's default of 128 bytes is slow
    std::string text;
    if (bytes.size() >= 18) { // the last 4 bytes hold the unpacked size modulo 2^32
        std::size_t size = 0;
        for (std::size_t i = 0; i < 4; ++i) {
            size |= std::size_t{static_cast<unsigned char>(bytes[bytes.size() - 4 + i])} << (8 * i);
        }
        text.reserve(size);
    }
    try {
        bio::filtering_istreambuf in;
        in.push(bio::gzip_decompressor(bio::zlib::default_window_bits, buffer_size), buffer_size);
        in.push(bio::array_source(bytes.data(), bytes.size()), buffer_size);
        bio::copy(in, bio::back_inserter(text), buffer_size);
    } catch (const std::exception& e) { // boost::iostreams::gzip_error, zlib_error, ...
        throw input_error(source_name, std::string("corrupt gzip (") + e.what() + ")");
    }
    return text;
}

/// The columns the reader uses, by name.
inline constexpr std::array<std::string_view, 10> crystal_db_columns = {
    "material_id",        "formula", "space_group", "elastic_tensor", "compliance_tensor",
    "elastic_anisotropy", "K_Voigt", "K_Reuss",     "G_Voigt",        "G_Reuss"};

/// Parser-callback state that drops the cells of unused columns (structure, cif, poscar, ...) while
/// parsing, so the DOM holds only what the reader needs (3x faster on the full file).
///
/// Active only when "columns" precedes "data" and names every needed column; rows then hold the
/// kept cells in column order. row_lengths records every row's full length, for validation.
struct column_filter {
    bool in_columns = false;              ///< parsing the value of the root key "columns"
    bool in_data = false;                 ///< parsing the value of the root key "data"
    std::vector<bool> keep;               ///< per column; empty keeps everything
    std::size_t position = 0;             ///< index of the next cell in the current row
    std::vector<std::size_t> row_lengths; ///< cells seen per entry of "data" (0 for a non-list)

    /// Sets `keep` from the parsed "columns" array, or leaves it empty when a needed column is
    /// missing.
    void set_columns(const nlohmann::json& columns) {
        if (!columns.is_array()) {
            return;
        }
        std::vector<bool> wanted(columns.size(), false);
        for (const std::string_view name : crystal_db_columns) {
            bool found = false;
            for (std::size_t i = 0; i < columns.size(); ++i) {
                if (columns[i].is_string() && columns[i].get_ref<const std::string&>() == name) {
                    wanted[i] = true;
                    found = true;
                }
            }
            if (!found) {
                return;
            }
        }
        keep = std::move(wanted);
    }

    /// The nlohmann parser callback: false drops the value just started.
    bool operator()(int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
        using event_t = nlohmann::json::parse_event_t;
        if (depth == 1 && event == event_t::key) {
            in_columns = parsed.is_string() && parsed.get_ref<const std::string&>() == "columns";
            in_data = parsed.is_string() && parsed.get_ref<const std::string&>() == "data";
        } else if (depth == 1 && event == event_t::array_end && in_columns) {
            set_columns(parsed);
        } else if (in_data && depth == 2) {
            if (event == event_t::array_start || event == event_t::object_start) {
                position = 0;
            } else if (event == event_t::array_end || event == event_t::object_end) {
                row_lengths.push_back(position);
            } else if (event == event_t::value) {
                row_lengths.push_back(0);
            }
        } else if (in_data && depth == 3 &&
                   (event == event_t::value || event == event_t::object_start ||
                    event == event_t::array_start)) {
            const std::size_t column = position++;
            return keep.empty() || (column < keep.size() && keep[column]);
        }
        return true;
    }
};

/// "record <i>" or "record <i> (<id>)" followed by ", field '<column>'".
inline std::string record_place(std::size_t record, std::string_view material_id,
                                std::string_view column) {
    std::string place = "record " + std::to_string(record);
    if (!material_id.empty()) {
        place += " (";
        place += material_id;
        place += ")";
    }
    place += ", field '";
    place += column;
    place += "'";
    return place;
}

/// Reads a finite number from a JSON value; `fail` is called with a reason when it is not one.
template <class Fail>
double json_finite(const nlohmann::json& value, Fail&& fail) {
    if (!value.is_number()) {
        fail(std::string("expected a number, found ") + value.type_name());
    }
    const double x = value.get<double>();
    if (!std::isfinite(x)) {
        fail("not a finite number");
    }
    return x;
}

/// Reads a 6x6 tensor from a numpy dict or a bare nested list; `fail` is called with a reason on
/// error.
template <class Fail>
Eigen::Matrix<double, 6, 6> json_tensor6(const nlohmann::json& cell, Fail&& fail) {
    const nlohmann::json* rows = &cell;
    if (cell.is_object()) {
        if (const auto dtype = cell.find("dtype");
            dtype != cell.end() && !(dtype->is_string() && *dtype == "float64")) {
            fail("numpy array dtype is " + dtype->dump() + ", expected \"float64\"");
        }
        const auto data = cell.find("data");
        if (data == cell.end()) {
            fail("numpy array dict has no \"data\" member");
        }
        rows = &*data;
    }
    if (!rows->is_array() || rows->size() != 6) {
        fail(rows->is_array()
                 ? "expected 6 rows, found " + std::to_string(rows->size())
                 : std::string("expected a 6x6 nested list or numpy array dict, found ") +
                       rows->type_name());
    }
    Eigen::Matrix<double, 6, 6> m;
    for (std::size_t r = 0; r < 6; ++r) {
        const nlohmann::json& row = (*rows)[r];
        if (!row.is_array() || row.size() != 6) {
            fail("row " + std::to_string(r + 1) + " is not a list of 6 numbers");
        }
        for (std::size_t c = 0; c < 6; ++c) {
            const nlohmann::json& entry = row[c];
            const std::string place =
                "entry (" + std::to_string(r + 1) + "," + std::to_string(c + 1) + ")";
            if (!entry.is_number()) {
                fail(place + " is not a number (" + entry.type_name() + ")");
            }
            const double x = entry.get<double>();
            if (!std::isfinite(x)) {
                fail(place + " is not finite");
            }
            m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = x;
        }
    }
    return m;
}

} // namespace detail

inline std::vector<crystal_record> parse_crystal_db(std::string_view bytes,
                                                    std::string_view source_name) {
    using nlohmann::json;
    std::string unpacked;
    std::string_view text = bytes;
    if (detail::is_gzip(bytes)) {
        unpacked = detail::gunzip(bytes, source_name);
        text = unpacked;
    }
    json root;
    detail::column_filter filter;
    try {
        root = json::parse(text.begin(), text.end(),
                           [&filter](int depth, json::parse_event_t event, json& parsed) {
                               return filter(depth, event, parsed);
                           });
    } catch (const json::parse_error& e) {
        throw input_error(source_name,
                          "invalid JSON at byte " + std::to_string(e.byte) + " (" + e.what() + ")");
    } catch (const json::exception& e) { // e.g. out_of_range for a number that overflows double
        throw input_error(source_name, std::string("invalid JSON (") + e.what() + ")");
    }
    unpacked.clear();
    unpacked.shrink_to_fit();
    if (!root.is_object()) {
        throw input_error(source_name,
                          std::string("expected a JSON object in pandas split layout "
                                      "{\"columns\": [...], \"data\": [...]}, found ") +
                              root.type_name());
    }
    const auto columns = root.find("columns");
    if (columns == root.end() || !columns->is_array()) {
        throw input_error(source_name, "field 'columns'", "missing, or not a list of column names");
    }
    // Position of each needed column in a row as parsed (after the filter dropped unused cells).
    const auto column_of = [&](std::string_view name) -> std::size_t {
        std::size_t kept_before = 0;
        for (std::size_t i = 0; i < columns->size(); ++i) {
            const json& c = (*columns)[i];
            if (c.is_string() && c.get_ref<const std::string&>() == name) {
                return filter.keep.empty() ? i : kept_before;
            }
            kept_before += (!filter.keep.empty() && filter.keep[i]) ? 1 : 0;
        }
        throw input_error(source_name, "field 'columns'",
                          "missing column '" + std::string(name) + "'");
    };
    const std::size_t col_id = column_of("material_id");
    const std::size_t col_formula = column_of("formula");
    const std::size_t col_group = column_of("space_group");
    const std::size_t col_c = column_of("elastic_tensor");
    const std::size_t col_s = column_of("compliance_tensor");
    const std::size_t col_au = column_of("elastic_anisotropy");
    const std::size_t col_kv = column_of("K_Voigt");
    const std::size_t col_kr = column_of("K_Reuss");
    const std::size_t col_gv = column_of("G_Voigt");
    const std::size_t col_gr = column_of("G_Reuss");

    const auto data = root.find("data");
    if (data == root.end() || !data->is_array()) {
        throw input_error(source_name, "field 'data'", "missing, or not a list of records");
    }
    std::vector<crystal_record> records;
    records.reserve(data->size());
    for (std::size_t i = 0; i < data->size(); ++i) {
        const json& row = (*data)[i];
        const std::size_t length =
            i < filter.row_lengths.size() ? filter.row_lengths[i] : row.size();
        if (!row.is_array() || length != columns->size()) {
            throw input_error(source_name, "record " + std::to_string(i),
                              row.is_array()
                                  ? "has " + std::to_string(length) + " values, expected " +
                                        std::to_string(columns->size()) + " (one per column)"
                                  : std::string("expected a list of values, found ") +
                                        row.type_name());
        }
        crystal_record rec;
        rec.record = i;
        std::string_view column;
        const auto fail = [&](const std::string& reason) {
            throw input_error(source_name, detail::record_place(i, rec.material_id, column),
                              reason);
        };
        const auto string_field = [&](std::size_t col, std::string_view name) {
            column = name;
            if (!row[col].is_string()) {
                fail(std::string("expected a string, found ") + row[col].type_name());
            }
            return row[col].get<std::string>();
        };
        const auto number_field = [&](std::size_t col, std::string_view name) {
            column = name;
            return detail::json_finite(row[col], fail);
        };
        rec.material_id = string_field(col_id, "material_id");
        rec.formula = string_field(col_formula, "formula");
        column = "space_group";
        if (!row[col_group].is_number_integer()) {
            fail(std::string("expected an integer, found ") + row[col_group].type_name());
        }
        const auto group = row[col_group].get<long long>();
        if (group < 1 || group > 230) {
            fail(std::to_string(group) + " is not a space-group number (1..230)");
        }
        rec.space_group = static_cast<int>(group);
        column = "elastic_tensor";
        rec.elastic_tensor = detail::json_tensor6(row[col_c], fail);
        column = "compliance_tensor";
        rec.compliance_tensor = detail::json_tensor6(row[col_s], fail);
        rec.elastic_anisotropy = number_field(col_au, "elastic_anisotropy");
        rec.k_voigt = number_field(col_kv, "K_Voigt");
        rec.k_reuss = number_field(col_kr, "K_Reuss");
        rec.g_voigt = number_field(col_gv, "G_Voigt");
        rec.g_reuss = number_field(col_gr, "G_Reuss");
        records.push_back(std::move(rec));
    }
    return records;
}

inline std::vector<crystal_record> read_crystal_db(const std::filesystem::path& path) {
    const std::string bytes = detail::read_binary_file(path);
    return parse_crystal_db(bytes, path.string());
}

} // namespace granvox::io
