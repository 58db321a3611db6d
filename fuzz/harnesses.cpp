/// @file harnesses.cpp  Fuzz harnesses (libFuzzer, from Clang) for every reader of user input:
/// the run configuration (JSON), the Voigt-matrix lines, the grain lines of `granvox minimize`,
/// stored packings (HDF5) and the other codes' files `granvox convert` reads (LAMMPS data and
/// dump, GSD, extended XYZ). One program for all five, the target chosen by the environment
/// variable GRANVOX_FUZZ_TARGET (config, matrix_lines, grain_lines, hdf5, formats), so that the
/// heavy headers are compiled once. tools/fuzz.sh builds and runs it; docs/FUZZING.md has the
/// results.
///
/// The contract each harness checks: on any input the reader returns or throws io::input_error
/// (or, for the configuration, the library's parameter_error): both are exit 2 with a message in
/// the CLI. Any other exception escapes and aborts (libFuzzer records the input as a crash), as
/// does a crash, a sanitizer report or an empty message.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include <unistd.h>

#include "grain_lines.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/io/matrix_lines.hpp"
#include "granvox/io/packing.hpp"
#include "granvox/io/packing_formats.hpp"
#include "granvox/io/scene_record.hpp"
#include "granvox/scene/walled_scene.hpp"
#include "granvox/workflow/run_config.hpp"

/// The target names, for messages (fuzz/replay.cpp checks its argument with the same parser).
extern const char* const granvox_fuzz_targets =
    "config, matrix_lines, grain_lines, hdf5 or formats";

/// Whether `name` is a target of LLVMFuzzerTestOneInput (GRANVOX_FUZZ_TARGET).
bool granvox_fuzz_target_known(std::string_view name);

namespace {

using namespace granvox;

enum class target { config, matrix_lines, grain_lines, hdf5, formats };

/// The target of a name; false if there is none.
bool parse_target(std::string_view s, target& t) {
    if (s == "config")
        t = target::config;
    else if (s == "matrix_lines")
        t = target::matrix_lines;
    else if (s == "grain_lines")
        t = target::grain_lines;
    else if (s == "hdf5")
        t = target::hdf5;
    else if (s == "formats")
        t = target::formats;
    else
        return false;
    return true;
}

target chosen_target() {
    const char* name = std::getenv("GRANVOX_FUZZ_TARGET");
    target t{};
    if (parse_target(name ? name : "", t))
        return t;
    std::fprintf(stderr, "set GRANVOX_FUZZ_TARGET to %s\n", granvox_fuzz_targets);
    std::abort();
}

/// A rejection must say why.
void require_message(const std::exception& e) {
    if (std::string_view(e.what()).empty()) {
        std::fprintf(stderr, "a rejection without a message\n");
        std::abort();
    }
}

void fuzz_config(const std::string& text) {
    try {
        const workflow::run_config c = workflow::parse_config(text, "fuzz.json");
        // Accepted: its canonical form must parse back to the same configuration.
        if (workflow::parse_config(c.canonical, "canonical").canonical != c.canonical)
            std::abort();
    } catch (const io::input_error& e) {
        require_message(e);
    } catch (const parameter_error& e) {
        require_message(e);
    }
}

void fuzz_matrix_lines(const std::string& text) {
    for (const int dim : {0, 2, 3}) {
        try {
            std::istringstream in(text);
            (void)io::read_voigt_matrices(in, "fuzz.txt", dim);
        } catch (const io::input_error& e) {
            require_message(e);
        }
    }
}

void fuzz_grain_lines(const std::string& text) {
    try {
        std::istringstream in(text);
        const auto lines = io::read_number_lines(in, "fuzz.txt");
        const int dim = cli::grain_lines_dimension(lines, "fuzz.txt", 0);
        if (dim == 2)
            (void)cli::grains_from_lines<2>(lines, "fuzz.txt", 10.0);
        else
            (void)cli::grains_from_lines<3>(lines, "fuzz.txt", 10.0);
    } catch (const io::input_error& e) {
        require_message(e);
    }
}

/// Everything a command reads from a packing file: the attribute table, the packing of either
/// dimension and, for walls, the mesh rebuilt and compared.
template <int D>
void read_stored(const io::h5_file& f) {
    const auto rec = io::read_packing<D, double>(f, "packing");
    (void)io::grain_state(rec);
    if (rec.boundary == "fix")
        (void)io::walls_of<walls<D, double, false>>(rec, "fuzz.h5");
    else if (rec.boundary == "flex")
        (void)io::walls_of<walls<D, double, true>>(rec, "fuzz.h5");
}

void fuzz_hdf5(const std::string& bytes) {
    static const std::string path = [] {
        const auto dir = std::filesystem::temp_directory_path();
        return (dir / ("granvox_fuzz_" + std::to_string(::getpid()) + ".h5")).string();
    }();
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), std::streamsize(bytes.size()));
    }
    try {
        const io::h5_file f(path, io::file_mode::read_only);
        (void)f.attribute_names();
        if (!f.is_group("packing"))
            return;
        (void)f.open_group("packing").attribute_names();
        const std::int64_t d = f.open_group("packing").attribute_int64("dimension");
        if (d == 2)
            read_stored<2>(f);
        else
            read_stored<3>(f);
    } catch (const io::input_error& e) {
        require_message(e);
    }
}

/// The same bytes as each of the other codes' formats, every frame choice: a record or
/// input_error, never another exception, a crash or a read out of bounds.
void fuzz_formats(const std::string& bytes) {
    static const std::string path = [] {
        const auto dir = std::filesystem::temp_directory_path();
        return (dir / ("granvox_fuzz_" + std::to_string(::getpid()) + ".txt")).string();
    }();
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), std::streamsize(bytes.size()));
    }
    using F = io::packing_format;
    for (const F f : {F::extxyz, F::lammps_data, F::lammps_dump, F::gsd})
        for (const long frame : {-1L, 0L, 1L}) {
            try {
                io::packing_source src;
                src.frame = frame;
                (void)io::read_packing_file(path, f, src);
            } catch (const io::input_error& e) {
                require_message(e);
            }
        }
}

} // namespace

bool granvox_fuzz_target_known(std::string_view name) {
    target t{};
    return parse_target(name, t);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const target t = chosen_target();
    const std::string input(reinterpret_cast<const char*>(data), size);
    switch (t) {
    case target::config:
        fuzz_config(input);
        break;
    case target::matrix_lines:
        fuzz_matrix_lines(input);
        break;
    case target::grain_lines:
        fuzz_grain_lines(input);
        break;
    case target::hdf5:
        fuzz_hdf5(input);
        break;
    case target::formats:
        fuzz_formats(input);
        break;
    }
    return 0;
}
