/// @file enum_names.test.cpp  Every enumeration named on the command line: each value's name
/// parses back to it, the names are distinct, and an unknown name is refused with a message that
/// lists the accepted ones and names the parameter as each route spells it (parameter_error.hpp).
#include <doctest/doctest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <string_view>

#include "granvox/core/enum_names.hpp"
#include "granvox/core/parameter_error.hpp"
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

TEST_CASE("a parameter error names its parameter as each route does") {
    // parse_option: the parameter in braces, spelled by the route that reports it.
    try {
        (void)jamming_protocol_names.parse_option("sweep_max", "slow");
        FAIL("an unknown name was accepted");
    } catch (const parameter_error& e) {
        CHECK(e.text() == "{sweep_max} must be paper, fast or enthalpy, got 'slow'");
        CHECK(std::string(e.what()) == "sweep_max must be paper, fast or enthalpy, got 'slow'");
        CHECK(e.spelled(cli_option) == "--sweep-max must be paper, fast or enthalpy, got 'slow'");
    }
    // Several names, a front end's own spelling (granvox sweep calls the pressure --pmin), and
    // braces that name nothing left as they are.
    const parameter_error e("{dp_max} must be >= {dp_min}; set {a {b");
    CHECK(std::string(e.what()) == "dp_max must be >= dp_min; set {a {b");
    CHECK(e.spelled(cli_option) == "--dp-max must be >= --dp-min; set {a {b");
    CHECK(e.spelled([](std::string_view n) {
        return n == "dp_min" ? std::string("--pmin") : cli_option(n);
    }) == "--dp-max must be >= --pmin; set {a {b");
    CHECK(std::string(parameter_error("no names {").what()) == "no names {");
    // Braces around what is not a name are text: JSON, an empty pair, a path, a capital.
    const parameter_error j("{n} got {\"a\": {}} in {dir}/x{Y}.h5");
    CHECK(std::string(j.what()) == "n got {\"a\": {}} in dir/x{Y}.h5");
    CHECK(j.spelled(cli_option) == "--n got {\"a\": {}} in --dir/x{Y}.h5");
    CHECK(std::string(parameter_error("").what()).empty());
    // A std::invalid_argument: callers that catch that (pybind11: ValueError) see Python's words.
    const std::invalid_argument& base = e;
    CHECK(std::string(base.what()).find("--") == std::string::npos);
}
