/// @file io_test_support.hpp  Helpers shared by the tests of granvox/io: temporary paths, data
/// directories, error text.
#pragma once

#include <granvox/io/error.hpp>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <string_view>
#include <system_error>

namespace granvox::io::test {

/// A unique path under the system temporary directory, removed (recursively) on destruction.
class temp_path {
  public:
    /// Reserves a fresh name ending in `suffix`; nothing is created.
    explicit temp_path(std::string_view suffix) {
        static std::atomic<unsigned> counter{0};
        std::random_device device;
        const std::string name = "granvox-io-test-" + std::to_string(device()) + "-" +
                                 std::to_string(counter.fetch_add(1)) + std::string(suffix);
        path_ = std::filesystem::temp_directory_path() / name;
    }
    temp_path(const temp_path&) = delete;
    temp_path& operator=(const temp_path&) = delete;
    ~temp_path() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }

    /// The reserved path.
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
    /// The reserved path as a string.
    [[nodiscard]] std::string string() const { return path_.string(); }

  private:
    std::filesystem::path path_;
};

/// Writes `bytes` to `path` (binary, truncating).
inline void write_file(const std::filesystem::path& path, std::string_view bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// The repository root: $GRANVOX_SOURCE_DIR, or "." when unset.
inline std::filesystem::path source_dir() {
    const char* dir = std::getenv("GRANVOX_SOURCE_DIR");
    return (dir != nullptr && *dir != '\0') ? std::filesystem::path(dir)
                                            : std::filesystem::path(".");
}

/// The what() of the exception of type E that `f` throws, or a marker text when it throws
/// nothing. Other exception types propagate (and fail the test).
template <class E, class F>
std::string error_text(F&& f, const char* none) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    }
    return none;
}

/// The what() of the input_error (bad input, failed read) that `f` throws.
template <class F>
std::string input_error_text(F&& f) {
    return error_text<input_error>(f, "<no input_error thrown>");
}

/// The what() of the output_error (failed write) that `f` throws.
template <class F>
std::string output_error_text(F&& f) {
    return error_text<output_error>(f, "<no output_error thrown>");
}

/// Whether `text` contains `part`.
inline bool contains(std::string_view text, std::string_view part) {
    return text.find(part) != std::string_view::npos;
}

} // namespace granvox::io::test
