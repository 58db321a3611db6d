/// @file main.cpp  The granvox command line: `granvox <subcommand> [options]`, like git.
#include <algorithm>
#include <array>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <span>
#include <string_view>

#include "command.hpp"
#include "granvox/core/allocator.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/version.hpp"

namespace granvox::cli {
int run_anisotropy(std::span<char*> args);
int run_convert(std::span<char*> args);
int run_crystals(std::span<char*> args);
int run_crystal_networks(std::span<char*> args);
int run_design(std::span<char*> args);
int run_elastic_analysis(std::span<char*> args);
int run_elastic_fit(std::span<char*> args);
int run_random_tensors(std::span<char*> args);
int run_rearrangements(std::span<char*> args);
int run_run(std::span<char*> args);
int run_jam(std::span<char*> args);
int run_minimize(std::span<char*> args);
int run_moduli(std::span<char*> args);
int run_sweep(std::span<char*> args);
int run_tessellate(std::span<char*> args);
int run_tessellation(std::span<char*> args);
int run_voxel_modes(std::span<char*> args);
} // namespace granvox::cli

namespace {

using granvox::cli::command;

const std::array commands{
    command{"anisotropy", "anisotropy measures of Voigt matrices read one per line",
            granvox::cli::run_anisotropy},
    command{"convert",
            "a packing between HDF5 and LAMMPS (data, dump), GSD (HOOMD) and extended XYZ",
            granvox::cli::run_convert},
    command{"crystals", "anisotropy statistics of the DFT crystal database (paper Fig. 2a)",
            granvox::cli::run_crystals},
    command{"crystal-networks",
            "spring networks of the cubic crystals along CrystalNN's bonds (paper App. D)",
            granvox::cli::run_crystal_networks},
    command{"design",
            "search assignments of voxel packings to a tessellation for an anisotropy goal",
            granvox::cli::run_design},
    command{"elastic-analysis",
            "directional moduli, wave speeds and closest symmetric tensors of Voigt matrices",
            granvox::cli::run_elastic_analysis},
    command{"elastic-fit",
            "the elastic tensor fitted to wave speeds or to Young's and shear moduli",
            granvox::cli::run_elastic_fit},
    command{"jam", "jam a bidisperse packing to a target pressure (periodic cell or voxel)",
            granvox::cli::run_jam},
    command{"minimize", "minimise a given configuration in a periodic box",
            granvox::cli::run_minimize},
    command{"moduli",
            "elastic modulus tensor of a stored packing (linear response or finite strain)",
            granvox::cli::run_moduli},
    command{"random-tensors", "sample cubic+triclinic random tensors to HDF5 (paper App. E)",
            granvox::cli::run_random_tensors},
    command{"rearrangements",
            "the smallest compression and shear that change a packing's contacts (paper Fig. 3)",
            granvox::cli::run_rearrangements},
    command{"run", "an ensemble from one configuration file into one crash-safe HDF5 store",
            granvox::cli::run_run},
    command{"sweep", "jam, compress through K pressures and store each packing with its moduli",
            granvox::cli::run_sweep},
    command{"tessellate",
            "assemble voxel packings into a tessellation, relax it, measure C (paper Fig. 5)",
            granvox::cli::run_tessellate},
    command{"tessellation",
            "describe the mesh alone of an n^D tessellation (no grains; `tessellate` builds one)",
            granvox::cli::run_tessellation},
    command{"voxel-modes", "zero modes of the empty flexible voxel (paper Fig. 1c)",
            granvox::cli::run_voxel_modes},
};

void print_usage(std::ostream& out) {
    out << "usage: granvox <command> [options]   (granvox <command> --help for details)\n\n"
           "commands:\n";
    std::size_t width = 0; // the longest name and two spaces
    for (const auto& c : commands)
        width = std::max(width, c.name.size() + 2);
    for (const auto& c : commands)
        out << "  " << c.name << std::string(width - c.name.size(), ' ') << c.summary << '\n';
    out << "\noptions:\n  --help" << std::string(width - 6, ' ') << "this text\n  --version"
        << std::string(width - 9, ' ') << "print the version\n";
}

} // namespace

int main(int argc, char** argv) {
    granvox::keep_freed_memory(); // core/allocator.hpp: no page faults per factorisation
    // A file size limit (ulimit -f) must fail a write with EFBIG, reported like a full disk, and
    // not kill the process with SIGXFSZ and no message; the writer children inherit this.
    std::signal(SIGXFSZ, SIG_IGN);
    if (argc < 2) {
        print_usage(std::cerr);
        return granvox::cli::exit_bad_input;
    }
    const std::string_view name = argv[1];
    if (name == "--help" || name == "-h" || name == "help") {
        print_usage(std::cout);
        return granvox::cli::exit_ok;
    }
    if (name == "--version") {
        std::cout << "granvox " << granvox::version_string << '\n';
        return granvox::cli::exit_ok;
    }
    for (const auto& c : commands)
        if (c.name == name) {
            const int code = c.run(std::span<char*>(argv + 1, static_cast<std::size_t>(argc - 1)));
            // After a file the disk refused (reported by now), HDF5's exit clean-up would crash
            // (io::detail::failed_close_seen): end without it, the output flushed.
            if (granvox::io::detail::failed_close_seen()) {
                std::cout.flush();
                std::fflush(nullptr);
                std::_Exit(code);
            }
            return code;
        }
    std::cerr << "granvox: unknown command '" << name << "'\n\n";
    print_usage(std::cerr);
    return granvox::cli::exit_bad_input;
}
