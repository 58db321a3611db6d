/// @file strict_json.hpp  JSON text parsed for a granvox input (a run configuration, a set of
/// measurements): a syntax error, or a key given twice in one object (JSON keeps the last one
/// silently), is an io::input_error naming the file and the key's path.
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "granvox/io/error.hpp"

namespace granvox::io {

/// The JSON value of `text`, read from `file` (for messages). Throws input_error "<file>: invalid
/// JSON: ..." or "<file>: field 'a.b' is given twice (...)".
inline nlohmann::json parse_strict_json(const std::string& text, const std::string& file) {
    // Per open object: its path and the keys seen in it.
    std::vector<std::pair<std::string, std::set<std::string>>> objects;
    std::string duplicate, last_key;
    const auto check_keys = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
        using event_t = nlohmann::json::parse_event_t;
        if (event == event_t::object_start) {
            objects.emplace_back(objects.empty() ? std::string()
                                                 : objects.back().first + last_key + ".",
                                 std::set<std::string>{});
        } else if (event == event_t::object_end) {
            objects.pop_back();
        } else if (event == event_t::key) {
            last_key = parsed.get<std::string>();
            if (!objects.back().second.insert(last_key).second && duplicate.empty())
                duplicate = objects.back().first + last_key;
        }
        return true;
    };
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text, check_keys);
    } catch (const nlohmann::json::exception& e) { // a syntax error, or a number out of range
        throw input_error(file, std::string("invalid JSON: ") + e.what());
    }
    if (!duplicate.empty())
        throw input_error(file, "field '" + duplicate +
                                    "' is given twice (JSON would keep the last one silently)");
    return j;
}

} // namespace granvox::io
