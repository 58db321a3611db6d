/// @file crystal_structures.hpp  Reader of crystal structures with their CrystalNN neighbour lists
/// (data/crystal_networks_2015.json.gz, made by tools/make_crystal_networks.py from the de Jong et
/// al. 2015 database; layout in docs/FORMAT.md, "Crystal structures"), from which
/// workflow/crystal_networks.hpp builds the paper's crystal spring networks (Appendix D).
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "granvox/io/crystal_db.hpp"
#include "granvox/io/error.hpp"

namespace granvox::io {

/// One entry of a site's neighbour list: site i is bonded to site j seen at fractional position
/// frac_j + image (image in lattice vectors), with CrystalNN's weight in (0, 1].
struct crystal_neighbour {
    int i = 0;
    int j = 0;
    Eigen::Vector3i image = Eigen::Vector3i::Zero();
    double weight = 1;
};

/// A crystal's unit cell and its sites' neighbour lists (directed: j in i's list need not mean i
/// in j's).
struct crystal_structure {
    std::string material_id;
    std::string formula;
    int space_group = 0;
    Eigen::Matrix3d lattice = Eigen::Matrix3d::Identity(); ///< columns: lattice vectors, Angstrom
    std::vector<std::string> species;                      ///< one per site
    Eigen::Matrix3Xd frac;                                 ///< fractional coordinates, 3 x sites
    std::vector<crystal_neighbour> neighbours;

    Eigen::Index sites() const { return frac.cols(); }
    /// Cartesian position of site s seen through `image`.
    Eigen::Vector3d position(int s, const Eigen::Vector3i& image = Eigen::Vector3i::Zero()) const {
        return lattice * (frac.col(s) + image.cast<double>());
    }
};

/// Parses the structures from the file contents `bytes` (gzip when they start with 1f 8b).
/// Throws input_error naming `source_name` and the crystal (index and material_id) and field on:
/// invalid JSON, a missing field or one of the wrong type, a lattice that is not 3 x 3, finite and
/// right-handed (det > 0), species and coordinates of different lengths, no sites, a non-finite
/// coordinate, a neighbour entry that is not [i, j, n1, n2, n3, weight] with sites in range,
/// integer images and a weight in (0, 1], or one that joins a site to itself without an image.
inline std::vector<crystal_structure> parse_crystal_structures(std::string_view bytes,
                                                               std::string_view source_name) {
    const std::string name(source_name);
    const std::string text =
        detail::is_gzip(bytes) ? detail::gunzip(bytes, name) : std::string(bytes);
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw input_error(name, std::string("invalid JSON: ") + e.what());
    }
    if (!doc.is_object() || !doc.contains("crystals") || !doc["crystals"].is_array())
        throw input_error(name, "field 'crystals' (an array of structures) is missing");
    std::vector<crystal_structure> out;
    const auto& list = doc["crystals"];
    out.reserve(list.size());
    for (std::size_t k = 0; k < list.size(); ++k) {
        const auto& c = list[k];
        std::string where = "crystal " + std::to_string(k);
        const auto fail = [&](const std::string& field, const std::string& what) {
            throw input_error(name, where + ", field '" + field + "': " + what);
        };
        if (!c.is_object())
            throw input_error(name, where + ": not an object");
        const auto field = [&](const char* f) -> const nlohmann::json& {
            if (!c.contains(f))
                fail(f, "missing");
            return c[f];
        };
        crystal_structure s;
        if (!field("material_id").is_string())
            fail("material_id", "not a string");
        s.material_id = c["material_id"].get<std::string>();
        where += " (" + s.material_id + ")";
        if (!field("formula").is_string())
            fail("formula", "not a string");
        s.formula = c["formula"].get<std::string>();
        if (!field("space_group").is_number_integer() || c["space_group"].get<long long>() < 1 ||
            c["space_group"].get<long long>() > 230)
            fail("space_group", "not a space-group number (1..230)");
        s.space_group = c["space_group"].get<int>();
        const auto& lat = field("lattice");
        if (!lat.is_array() || lat.size() != 3)
            fail("lattice", "not 3 rows");
        for (int r = 0; r < 3; ++r) {
            if (!lat[r].is_array() || lat[r].size() != 3)
                fail("lattice", "not 3 x 3");
            for (int a = 0; a < 3; ++a) {
                if (!lat[r][a].is_number())
                    fail("lattice", "not numbers");
                s.lattice(a, r) = lat[r][a].get<double>(); // rows of the file: lattice vectors
            }
        }
        if (!s.lattice.allFinite() || !(s.lattice.determinant() > 0))
            fail("lattice", "not finite with det > 0");
        const auto& sp = field("species");
        const auto& fr = field("frac");
        if (!sp.is_array() || !fr.is_array() || sp.size() != fr.size() || sp.empty())
            fail("frac", "species and frac must be arrays of the same positive length");
        s.frac.resize(3, Eigen::Index(fr.size()));
        for (std::size_t i = 0; i < fr.size(); ++i) {
            if (!sp[i].is_string())
                fail("species", "not strings");
            s.species.push_back(sp[i].get<std::string>());
            if (!fr[i].is_array() || fr[i].size() != 3)
                fail("frac", "site " + std::to_string(i) + " has not 3 coordinates");
            for (int a = 0; a < 3; ++a) {
                if (!fr[i][a].is_number() || !std::isfinite(fr[i][a].get<double>()))
                    fail("frac", "site " + std::to_string(i) + " has a non-finite coordinate");
                s.frac(a, Eigen::Index(i)) = fr[i][a].get<double>();
            }
        }
        const auto& nb = field("neighbours");
        if (!nb.is_array())
            fail("neighbours", "not an array");
        for (std::size_t e = 0; e < nb.size(); ++e) {
            const auto& n = nb[e];
            const std::string entry = "entry " + std::to_string(e);
            if (!n.is_array() || n.size() != 6)
                fail("neighbours", entry + " is not [i, j, n1, n2, n3, weight]");
            int v[5];
            for (int q = 0; q < 5; ++q) {
                if (!n[q].is_number_integer())
                    fail("neighbours", entry + " has a non-integer site or image");
                const auto w = n[q].get<long long>();
                if (w < -1000000 || w > 1000000)
                    fail("neighbours", entry + " has a site or image beyond 10^6");
                v[q] = int(w);
            }
            crystal_neighbour cn;
            cn.i = v[0];
            cn.j = v[1];
            cn.image = {v[2], v[3], v[4]};
            if (cn.i < 0 || cn.j < 0 || cn.i >= s.sites() || cn.j >= s.sites())
                fail("neighbours",
                     entry + " names a site outside 0.." + std::to_string(s.sites() - 1));
            if (!n[5].is_number() || !(n[5].get<double>() > 0) || !(n[5].get<double>() <= 1))
                fail("neighbours", entry + " has a weight outside (0, 1]");
            cn.weight = n[5].get<double>();
            if (cn.i == cn.j && cn.image.isZero())
                fail("neighbours",
                     entry + " joins site " + std::to_string(cn.i) + " to itself without an image");
            s.neighbours.push_back(cn);
        }
        out.push_back(std::move(s));
    }
    return out;
}

/// Reads the structures file at `path` (gzip or plain JSON) with parse_crystal_structures.
inline std::vector<crystal_structure> read_crystal_structures(const std::filesystem::path& path) {
    return parse_crystal_structures(detail::read_binary_file(path), path.string());
}

} // namespace granvox::io
