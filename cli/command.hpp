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

/// The value of a command-line option from its table: a usage error (exit 2) names the option,
/// what it accepts and what it got.
template <class E, std::size_t K>
E parse_option(const enum_names<E, K>& names, std::string_view option, std::string_view s) {
    try {
        return names.parse_option(option, s);
    } catch (const std::invalid_argument& e) {
        throw usage_error(e.what());
    }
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

/// A computation that ran and did not succeed (a jamming whose minimisation stalled): exit 1 with
/// its diagnosis, not an internal error.
struct computation_failed : std::runtime_error {
    using std::runtime_error::runtime_error;
};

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
    } catch (const granvox::io::io_error& e) {
        std::cerr << "granvox " << name << ": " << e.what() << '\n';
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
                } else {
                    std::printf("%s:%s\n", name, v.empty() ? " none" : "");
                    for (const auto& s : v)
                        std::printf("  - %s\n", s.c_str());
                }
            },
            f.value);
    }
}

/// Which process writes a file (write_h5_atomically).
enum class writer {
    child,    ///< a child process (fork): the default, for single-threaded callers
    this_one, ///< this process: where other threads may be running (fork is unsafe there)
};

/// Creates the HDF5 file `path` with the root attributes granvox_version and command, lets
/// `fill` write the rest, and only then moves it into place: the file is written to
/// `path.partial` and renamed, so a failed write leaves an existing `path` untouched and no
/// partial file behind. The file is closed (flushed) before the rename: HDF5 writes its metadata
/// and cached chunks at close, where a full disk shows.
///
/// By default the writing happens in a child process (fork), the parent waiting for it. HDF5
/// 1.10 does not survive a write the disk refuses: after one, closing the file double-frees
/// inside the library (H5Ocopy of a chunked dataset) or crashes at exit (measured with
/// `ulimit -f`, tests/cli/run.test.sh). In the child the failure ends only the child; the parent,
/// whose HDF5 state never saw the file, reports it (io::output_error with the child's message,
/// or the signal that ended it) and goes on. `fill` must not change the parent's state (it runs
/// in the child's copy). A process with other threads running (`granvox run --threads K`, MPI,
/// Python) passes writer::this_one: a child forked there can deadlock on a lock another thread
/// held (AddressSanitizer's allocator did, in CI), so there the write fails in this process: the
/// failure is reported as well, the partial file removed, and the program ends without HDF5's
/// exit clean-up, which would crash on the refused file (io::detail::failed_close_seen,
/// cli/main.cpp). The Python module cannot skip it: there a refused write raises, the files
/// already written are intact, and the interpreter may crash at exit (docs/FUZZING.md).
template <class Fill>
void write_h5_atomically(const std::string& path, std::string_view command, Fill&& fill,
                         writer who = writer::child) {
    const std::filesystem::path target(path), tmp(path + ".partial");
    std::error_code ec;
    auto write_file = [&] {
        io::h5_file f(tmp, io::file_mode::create);
        f.set_attribute("granvox_version", version_string);
        f.set_attribute("command", command);
        fill(f);
        f.close();
    };
    auto move_into_place = [&] {
        std::filesystem::rename(tmp, target, ec);
        if (ec)
            throw io::output_error(path,
                                   "cannot move " + tmp.string() + " into place: " + ec.message());
    };
    if (who == writer::this_one) {
        try {
            write_file();
        } catch (...) {
            std::filesystem::remove(tmp, ec);
            throw;
        }
        move_into_place();
        return;
    }
    int channel[2];
    if (::pipe(channel) != 0)
        throw io::output_error(path, "cannot write: no pipe for the writer process");
    std::fflush(nullptr); // nothing buffered is written twice
    const pid_t child = ::fork();
    if (child < 0) {
        ::close(channel[0]);
        ::close(channel[1]);
        throw io::output_error(path, "cannot write: fork failed");
    }
    if (child == 0) { // the writer: report, then _exit (no atexit handlers: HDF5's may crash)
        ::close(channel[0]);
        std::string failure;
        try {
            write_file();
        } catch (const std::exception& e) {
            failure = e.what();
            if (failure.empty())
                failure = "write failed";
        } catch (...) {
            failure = "write failed";
        }
        std::size_t done = 0;
        while (done < failure.size()) {
            const ssize_t n = ::write(channel[1], failure.data() + done, failure.size() - done);
            if (n <= 0)
                break;
            done += std::size_t(n);
        }
        ::close(channel[1]);
        ::_exit(failure.empty() ? 0 : 1);
    }
    ::close(channel[1]);
    std::string failure;
    char buffer[512];
    for (ssize_t n; (n = ::read(channel[0], buffer, sizeof buffer)) != 0;) {
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            break;
        failure.append(buffer, std::size_t(n));
    }
    ::close(channel[0]);
    int status = 0;
    while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
    const bool written = WIFEXITED(status) && WEXITSTATUS(status) == 0 && failure.empty();
    if (!written) {
        std::filesystem::remove(tmp, ec);
        if (failure.empty())
            failure = WIFSIGNALED(status)
                          ? "the HDF5 library crashed writing it (signal " +
                                std::to_string(WTERMSIG(status)) + "): is the disk full?"
                          : "the writer process failed";
        const std::string prefix = tmp.string() + ": ";
        if (failure.rfind(prefix, 0) == 0)
            failure = tmp.filename().string() + ": " + failure.substr(prefix.size());
        throw io::output_error(path, failure);
    }
    move_into_place();
}

/// Writes `j` to stdout, pretty-printed, with a trailing newline.
inline void print_json(const nlohmann::json& j) {
    std::cout << j.dump(2) << '\n';
}

} // namespace granvox::cli
