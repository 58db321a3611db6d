/// @file command.hpp  Shared plumbing of the granvox CLI: subcommand table, option parsing,
/// error handling (exit 2 for bad input or usage), and text/JSON output.
#pragma once

#include <charconv>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <span>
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

/// Parses `args` (args[0] is the subcommand name) into a variables_map. Prints the help text and
/// returns false when --help was given.
inline bool parse_options(std::span<char*> args, const po::options_description& visible,
                          const po::positional_options_description& positional,
                          po::variables_map& vm, std::string_view usage) {
    try {
        po::store(po::command_line_parser(static_cast<int>(args.size()), args.data())
                      .options(visible)
                      .positional(positional)
                      .run(),
                  vm);
        if (vm.count("help")) {
            std::cout << "usage: " << usage << "\n\n" << visible << '\n';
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
