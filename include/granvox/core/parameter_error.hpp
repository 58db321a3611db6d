/// @file parameter_error.hpp  A workflow parameter that cannot run, named the way each caller
/// names it. The library writes its message once, every parameter in braces:
///
///   throw parameter_error("{free_exterior} must be >= 0, got -1");
///
/// what() spells the names as Python does (`free_exterior must be >= 0, got -1`: the keyword
/// argument); spelled(cli_option) as the command line does (`--free-exterior must be >= 0`). A
/// front end whose own name differs from the library's (granvox sweep calls the jamming pressure
/// --pmin) passes its own spelling. So the check lives in the library, once, and each route
/// gives the user the words of the route they used. Only a name in braces is spelled (a
/// lower-case identifier, parameter_name): braces in quoted values, JSON or paths stay as they are.
#pragma once

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace granvox {

namespace detail {

/// Whether s is a parameter's name: a lower-case letter, then lower-case letters, digits and
/// underscores. Braces around anything else (JSON, a path, an empty pair) are text.
constexpr bool parameter_name(std::string_view s) {
    if (s.empty() || !(s[0] >= 'a' && s[0] <= 'z'))
        return false;
    for (const char c : s)
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'))
            return false;
    return true;
}

/// text with every "{name}" (a parameter_name) replaced by spell(name); other braces kept.
template <class Spell>
std::string spell_parameters(std::string_view text, Spell&& spell) {
    std::string out;
    for (std::size_t k = 0; k < text.size();) {
        const std::size_t open = text.find('{', k);
        if (open == std::string_view::npos) {
            out += text.substr(k);
            break;
        }
        const std::size_t close = text.find('}', open);
        out += text.substr(k, open - k);
        if (close != std::string_view::npos &&
            parameter_name(text.substr(open + 1, close - open - 1))) {
            out += spell(text.substr(open + 1, close - open - 1));
            k = close + 1;
        } else {
            out += '{';
            k = open + 1;
        }
    }
    return out;
}

} // namespace detail

/// A parameter's name as a Python keyword argument: the name itself.
inline std::string python_name(std::string_view name) {
    return std::string(name);
}

/// A parameter's name as a command-line option: "--" and the name, '_' written '-'; a stored
/// model's file and group (Python's path and group) are the CLI's --in and --path.
inline std::string cli_option(std::string_view name) {
    if (name == "path")
        return "--in";
    if (name == "group")
        return "--path";
    std::string out = "--";
    for (const char c : name)
        out += c == '_' ? '-' : c;
    return out;
}

/// See the file comment. Derives from std::invalid_argument: a caller that catches that (as
/// pybind11 does, as ValueError) sees the Python spelling.
class parameter_error : public std::invalid_argument {
  public:
    explicit parameter_error(std::string text)
        : std::invalid_argument(detail::spell_parameters(text, python_name)),
          text_(std::move(text)) {}

    /// The message with the names in braces.
    const std::string& text() const { return text_; }

    /// The message with each name spelled by spell(name).
    template <class Spell>
    std::string spelled(Spell&& spell) const {
        return detail::spell_parameters(text_, spell);
    }

  private:
    std::string text_;
};

/// Throws parameter_error "{name} must be positive and finite, got X" unless v is: the one
/// message of every positive real parameter (an infinity or NaN is named as what it is).
inline void require_positive(const char* name, double v) {
    if (!(v > 0) || !std::isfinite(v)) {
        char got[64];
        std::snprintf(got, sizeof got, "%g", v);
        throw parameter_error("{" + std::string(name) + "} must be positive and finite, got " +
                              got);
    }
}

/// The numbers of a comma-separated list, "1e-7,1e-5,0.001" (the parameter `name`, for the
/// message): throws parameter_error "{name}: 'x' is not a number" on an item that is not one
/// whole number (an empty item included). An empty text is an empty list.
inline std::vector<double> number_list(const char* name, const std::string& text) {
    std::vector<double> out;
    if (text.empty())
        return out;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text.find(',', start);
        const std::string item =
            text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        std::size_t used = 0;
        double v = 0;
        try {
            v = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != item.size())
            throw parameter_error("{" + std::string(name) + "}: '" + item + "' is not a number");
        out.push_back(v);
        if (comma == std::string::npos)
            return out;
        start = comma + 1;
    }
}

} // namespace granvox
