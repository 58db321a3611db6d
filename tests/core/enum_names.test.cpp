/// @file enum_names.test.cpp  Every enumeration named on the command line: each value's name
/// parses back to it, the names are distinct, and an unknown name is refused with a message that
/// lists the accepted ones.
#include <doctest/doctest.h>

#include <set>
#include <string>

#include "granvox/core/enum_names.hpp"
#include "granvox/elastic/finite_strain.hpp"
#include "granvox/elastic/moduli.hpp"
#include "granvox/linalg/factorisation.hpp"
#include "granvox/packing/jamming.hpp"
#include "granvox/tensor/anisotropy.hpp"

using namespace granvox;

namespace {

template <class E, std::size_t K>
void round_trip(const enum_names<E, K>& names) {
    CAPTURE(std::string(names.what));
    std::set<std::string_view> seen;
    for (const auto& [value, name] : names.table) {
        CHECK(names.name(value) == name);
        CHECK(names.parse(name) == value);
        CHECK(seen.insert(name).second);
    }
    try {
        (void)names.parse("no-such-name");
        FAIL("an unknown name was accepted");
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        CHECK(msg.find("'no-such-name'") != std::string::npos);
        CHECK(msg.find(std::string(names.what)) != std::string::npos);
        for (const auto& [value, name] : names.table)
            CHECK(msg.find(std::string(name)) != std::string::npos);
    }
}

} // namespace

TEST_CASE("enumeration names parse back to their values; unknown names are refused") {
    round_trip(elastic::definition_names);
    round_trip(elastic::difference_names);
    round_trip(linalg::factorisation_names);
    round_trip(jamming_protocol_names);
    round_trip(convention_names);
    // The free functions are the tables.
    CHECK(linalg::to_string(linalg::factorisation::supernodal) == "supernodal");
    CHECK(elastic::parse_definition("stress") == elastic::definition::stress);
    CHECK(parse_jamming_protocol("fast") == jamming_protocol::fast);
}

TEST_CASE("the list of accepted names reads as a sentence") {
    CHECK(linalg::factorisation_names.expected() == "automatic, simplicial or supernodal");
    CHECK(elastic::definition_names.expected() == "energy or stress");
    constexpr enum_names<int, 1> one{"thing", {{{0, "only"}}}};
    CHECK(one.expected() == "only");
    CHECK(one.name(1) == "?");
}
