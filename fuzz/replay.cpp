/// @file replay.cpp  The fuzz harnesses (harnesses.cpp) without libFuzzer: every file of the given
/// directories through one target, so that the tests build the harnesses with the project's own
/// compiler and replay the corpus (fuzz/corpus/<target>/: seeds and the inputs that once failed)
/// under the check tree's sanitizers (ctest "fuzz/<target>"; tests/CMakeLists.txt). tools/fuzz.sh
/// is the fuzzer itself (Clang's libFuzzer).
///
/// usage: fuzz_replay TARGET DIR...   TARGET: config, matrix_lines, grain_lines or hdf5
/// Exit 0 when every input passed (a harness aborts on a contract breach), 2 on bad usage or an
/// empty corpus.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

// fuzz/harnesses.cpp
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern const char* const granvox_fuzz_targets;
bool granvox_fuzz_target_known(std::string_view name);

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: fuzz_replay TARGET DIR...\n");
        return 2;
    }
    if (!granvox_fuzz_target_known(argv[1])) {
        std::fprintf(stderr, "fuzz_replay: TARGET must be %s, got '%s'\n", granvox_fuzz_targets,
                     argv[1]);
        return 2;
    }
    ::setenv("GRANVOX_FUZZ_TARGET", argv[1], 1);
    std::vector<std::filesystem::path> files;
    for (int k = 2; k < argc; ++k)
        for (const auto& e : std::filesystem::directory_iterator(argv[k]))
            if (e.is_regular_file())
                files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) {
        std::fprintf(stderr, "fuzz_replay: no inputs in the given directories\n");
        return 2;
    }
    for (const auto& f : files) {
        std::ifstream in(f, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
        if (!in.good() && !in.eof()) {
            std::fprintf(stderr, "fuzz_replay: cannot read %s\n", f.c_str());
            return 2;
        }
        std::printf("%s\n", f.filename().c_str());
        std::fflush(stdout);
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    }
    std::printf("fuzz_replay %s: %zu inputs, every one returned or was refused with a message\n",
                argv[1], files.size());
    return 0;
}
