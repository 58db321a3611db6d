/// @file command.hpp  Shared plumbing of the granvox CLI: subcommand table, option parsing,
/// error handling (exit 2 for bad input or usage), and text/JSON output.
#pragma once

#include <charconv>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include "granvox/core/enum_names.hpp"
#include "granvox/core/failure.hpp"
#include "granvox/core/parameter_error.hpp"
#include "granvox/io/atomic_write.hpp"
#include "granvox/io/error.hpp"
#include "granvox/io/fields.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/version.hpp"

namespace granvox::cli {

namespace po = boost::program_options;

/// Exit codes: 0 success, 1 internal failure, 2 bad input or usage.
inline constexpr int exit_ok = 0;
inline constexpr int exit_failure = 1;
inline constexpr int exit_bad_input = 2;

/// A wrong command line (unknown option, missing argument, out-of-range value).
struct usage_error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// A seed on the command line: an integer in [0, 2^63 - 1] (what the files store as int64).
/// program_options alone would read "-1" into an unsigned option as 2^64 - 1; seed_option()
/// refuses it ("the argument ('-1') for option '--seed' is invalid", exit 2).
struct seed_value {
    std::uint64_t value = 0;
};

/// program_options' hook for seed_value (found by argument-dependent lookup).
inline void validate(boost::any& v, const std::vector<std::string>& values, seed_value*, int) {
    po::validators::check_first_occurrence(v);
    const std::string& s = po::validators::get_single_string(values);
    std::uint64_t x = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
    if (s.empty() || r.ec != std::errc{} || r.ptr != s.data() + s.size() ||
        x > std::uint64_t(std::numeric_limits<std::int64_t>::max()))
        throw po::invalid_option_value(s);
    v = seed_value{x};
}

/// The value of a seed option, written to `target` (its current value is the default).
inline po::typed_value<seed_value>* seed_option(std::uint64_t& target) {
    return po::value<seed_value>()
        ->default_value(seed_value{target}, std::to_string(target))
        ->notifier([&target](const seed_value& s) { target = s.value; });
}

/// The shortest text that reads back as v ("1e-09", "0.05"): how --help shows a default number.
inline std::string shortest(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

/// One subcommand: its name, a one-line summary, and its entry point.
struct command {
    std::string_view name;
    std::string_view summary;
    std::function<int(std::span<char*>)> run;
};

/// The usage line of command `name`, generated from its options so that it lists every one (one
/// rule for every command, docs/CLI.md): required options as "--name VALUE", others in
/// brackets, flags as "[--name]", positional arguments by their value names. VALUE is the
/// option's value_name, else its name in capitals.
inline std::string usage_line(std::string_view name, const po::options_description& opts,
                              const po::positional_options_description& positional) {
    std::vector<std::string> positional_names;
    for (unsigned k = 0; k < positional.max_total_count() && k < 8; ++k)
        positional_names.push_back(positional.name_for_position(k));
    std::string required, optional, tail;
    for (const auto& o : opts.options()) {
        const std::string& n = o->long_name();
        if (n == "help")
            continue;
        const auto* sem = o->semantic().get();
        std::string value = sem->name();
        value = value.substr(0, value.find(" (="));
        if (value == "arg" || value.empty()) {
            value = n;
            for (char& c : value)
                c = c == '-' ? '_' : char(std::toupper(static_cast<unsigned char>(c)));
        }
        const bool flag = sem->max_tokens() == 0;
        const bool is_positional = std::find(positional_names.begin(), positional_names.end(), n) !=
                                   positional_names.end();
        if (is_positional) {
            tail += sem->is_required() ? " " + value : " [" + value + "]";
        } else if (flag) {
            optional += " [--" + n + "]";
        } else if (sem->is_required()) {
            required += " --" + n + " " + value;
            if (sem->is_composing()) // given more than once: --library A --library B
                required += " [--" + n + " ...]";
        } else {
            optional += " [--" + n + " " + value + "]";
        }
    }
    return "granvox " + std::string(name) + required + optional + tail;
}

/// The help text of `opts` with every default number as it would be typed: "(=0.05)", not
/// "(=0.050000000000000003)" (Boost prints doubles to 17 digits); each shortened number is
/// padded back to its length, so the descriptions stay in their column.
inline std::string help_text(const po::options_description& opts) {
    std::ostringstream raw;
    raw << opts;
    std::string text = raw.str(), out;
    std::size_t k = 0;
    while (k < text.size()) {
        const std::size_t at = text.find("(=", k);
        if (at == std::string::npos) {
            out += text.substr(k);
            break;
        }
        out += text.substr(k, at + 2 - k);
        const std::size_t end = text.find(')', at);
        const std::string number = text.substr(at + 2, end == std::string::npos ? 0 : end - at - 2);
        double v = 0;
        const auto r = std::from_chars(number.data(), number.data() + number.size(), v);
        const bool real = r.ec == std::errc() && r.ptr == number.data() + number.size() &&
                          number.find_first_of(".eE") != std::string::npos;
        const std::string typed = real ? shortest(v) : number;
        out += typed;
        if (end != std::string::npos && typed.size() < number.size()) {
            out += ')';
            out += std::string(number.size() - typed.size(), ' ');
            k = end + 1;
            continue;
        }
        k = at + 2 + number.size();
    }
    return out;
}

/// Parses `args` (args[0] is the subcommand name) into a variables_map. Prints the usage line of
/// command `name` (usage_line), `about` (a paragraph, when given) and the options, and returns
/// false, when --help was given.
inline bool parse_options(std::span<char*> args, const po::options_description& visible,
                          const po::positional_options_description& positional,
                          po::variables_map& vm, std::string_view name,
                          std::string_view about = {}) {
    try {
        po::store(po::command_line_parser(static_cast<int>(args.size()), args.data())
                      .options(visible)
                      .positional(positional)
                      .run(),
                  vm);
        if (vm.count("help")) {
            std::cout << "usage: " << usage_line(name, visible, positional) << "\n\n";
            if (!about.empty())
                std::cout << about << "\n\n";
            std::cout << help_text(visible) << '\n';
            return false;
        }
        po::notify(vm);
    } catch (const po::error& e) {
        throw usage_error(std::string(e.what()) + " (see --help)");
    }
    return true;
}

using granvox::computation_failed; // core/failure.hpp: exit 1 with its diagnosis

/// Runs a subcommand body, mapping errors to messages on stderr and exit codes.
template <class F>
int guarded(std::string_view name, F&& body) {
    try {
        return body();
    } catch (const computation_failed& e) {
        std::cerr << "granvox " << name << ": " << e.what() << '\n';
        return exit_failure;
    } catch (const usage_error& e) {
        std::cerr << "granvox " << name << ": " << e.what() << '\n';
    } catch (const parameter_error& e) { // a library check: the names as options
        std::cerr << "granvox " << name << ": " << e.spelled(cli_option) << '\n';
    } catch (const granvox::io::io_error& e) {
        std::cerr << "granvox " << name << ": " << e.spelled(cli_option) << '\n';
    } catch (const std::invalid_argument& e) {
        std::cerr << "granvox " << name << ": " << e.what() << '\n';
    } catch (const std::exception& e) {
        std::cerr << "granvox " << name << ": internal error: " << e.what() << '\n';
        return exit_failure;
    }
    return exit_bad_input;
}

/// A field table as text, one field a line ("name: value"; a matrix as indented rows, a list
/// of texts one per line, "none" when empty).
inline void print_fields(const std::vector<field>& table) {
    for (const field& f : table) {
        std::visit(
            [&](const auto& v) {
                using V = std::decay_t<decltype(v)>;
                const char* name = f.name.c_str();
                if constexpr (std::is_same_v<V, bool>) {
                    std::printf("%s: %s\n", name, v ? "true" : "false");
                } else if constexpr (std::is_same_v<V, std::int64_t>) {
                    std::printf("%s: %lld\n", name, static_cast<long long>(v));
                } else if constexpr (std::is_same_v<V, double>) {
                    std::printf("%s: %.10g\n", name, v);
                } else if constexpr (std::is_same_v<V, std::string>) {
                    std::printf("%s: %s\n", name, v.c_str());
                } else if constexpr (std::is_same_v<V, Eigen::MatrixXd>) {
                    std::printf("%s:\n", name);
                    for (Eigen::Index m = 0; m < v.rows(); ++m) {
                        for (Eigen::Index n = 0; n < v.cols(); ++n)
                            std::printf(" %15.8e", v(m, n));
                        std::printf("\n");
                    }
                } else if constexpr (std::is_same_v<V, Eigen::VectorXd>) {
                    std::printf("%s:", name);
                    for (Eigen::Index k = 0; k < v.size(); ++k)
                        std::printf(" %.8e", v[k]);
                    std::printf("\n");
                } else if constexpr (std::is_same_v<V, std::vector<std::int64_t>>) {
                    std::printf("%s:%s", name, v.empty() ? " none" : "");
                    for (const std::int64_t k : v)
                        std::printf(" %lld", static_cast<long long>(k));
                    std::printf("\n");
                } else {
                    std::printf("%s:%s\n", name, v.empty() ? " none" : "");
                    for (const auto& s : v)
                        std::printf("  - %s\n", s.c_str());
                }
            },
            f.value);
    }
}

using io::update_h5_atomically;
using io::write_h5_atomically;
using io::writer;

/// Writes `j` to stdout, pretty-printed, with a trailing newline.
inline void print_json(const nlohmann::json& j) {
    std::cout << j.dump(2) << '\n';
}

} // namespace granvox::cli
