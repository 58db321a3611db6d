/// @file allocator.test.cpp  keep_freed_memory() (core/allocator.hpp) does what it says on glibc
/// and Linux: a freed block of a few MiB stays in the process (the next one of that size gets the
/// same address, no new pages) and lies in a range advised for transparent huge pages
/// (/proc/self/smaps flags it "hg") wherever the kernel offers them.
#include <doctest/doctest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "granvox/core/allocator.hpp"

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool sanitized = true; // AddressSanitizer owns malloc: mallopt has no effect
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool sanitized = true;
#else
constexpr bool sanitized = false;
#endif
#else
constexpr bool sanitized = false;
#endif

/// The VmFlags of the mapping that holds address a (/proc/self/smaps), or "" if none.
std::string vm_flags_of(std::uintptr_t a) {
    std::ifstream in("/proc/self/smaps");
    std::string line;
    bool inside = false;
    while (std::getline(in, line)) {
        unsigned long lo = 0, hi = 0;
        char dash = 0;
        std::istringstream head(line);
        if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
            inside = a >= lo && a < hi;
            continue;
        }
        if (inside && line.rfind("VmFlags:", 0) == 0)
            return line.substr(8);
    }
    return "";
}

bool huge_pages_offered() {
    std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string s;
    std::getline(in, s);
    return !s.empty() && s.find("[never]") == std::string::npos;
}

} // namespace

TEST_CASE("keep_freed_memory keeps freed blocks in the process, advised for huge pages") {
#if defined(__GLIBC__) && defined(__linux__)
    if (sanitized) {
        MESSAGE("skipped: the sanitizers replace malloc");
        return;
    }
    REQUIRE(granvox::keep_freed_memory());
    const std::size_t bytes = std::size_t(8) << 20;
    char* a = static_cast<char*>(std::malloc(bytes));
    REQUIRE(a != nullptr);
    for (std::size_t k = 0; k < bytes; k += 4096)
        a[k] = 1;
    const auto where = reinterpret_cast<std::uintptr_t>(a);
    const std::string flags = vm_flags_of(where + bytes / 2);
    CAPTURE(flags);
    std::free(a);
    char* b = static_cast<char*>(std::malloc(bytes));
    CHECK(reinterpret_cast<std::uintptr_t>(b) == where); // the same block: nothing was unmapped
    std::free(b);
    CHECK(!flags.empty());
    if (huge_pages_offered())
        CHECK(flags.find(" hg") != std::string::npos);
    else
        MESSAGE("transparent huge pages are off on this kernel: no advice to check");
#else
    CHECK(!granvox::keep_freed_memory());
#endif
}
