/// @file allocator.hpp  Process-wide allocator setting for programs that call the sparse
/// factorisations many times.
///
/// Every linear-response call allocates and frees buffers of 0.1-10 MB (triplets, the factor,
/// its workspace). glibc serves such blocks by mmap or returns them to the system by trimming the
/// heap, so the next call faults every page in again; on the virtual machines this project runs
/// on a page fault costs microseconds, and for a 2D N = 256 packing that was 3/4 of the time of
/// linear response (1.9 ms against 0.46 ms; docs/BENCHMARKS.md). keep_freed_memory() makes glibc
/// keep freed memory in the process (mmap threshold 256 MiB, trim threshold 1 GiB, top pad
/// 64 MiB), and on Linux grows the heap by 96 MiB of address space at once, marked for
/// transparent huge pages (madvise; no page of it is touched here): a fresh process that then
/// touches its first megabytes of factor, workspace and triplets faults 2 MiB pages instead of
/// 4 KiB ones (a cold `granvox moduli`, docs/BENCHMARKS.md "Where a FIRE step goes"). It changes
/// no result. A library does not change a process setting on its own: the granvox CLI, benchmarks
/// and examples call it first thing in main(); other programs may.
#pragma once

#include <cstdint>
#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace granvox {

/// Keeps freed heap memory in the process (glibc); a no-op elsewhere. Returns true if applied.
inline bool keep_freed_memory() {
#if defined(__GLIBC__)
    const bool kept = mallopt(M_MMAP_THRESHOLD, 256 << 20) == 1 &&
                      mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1 && mallopt(M_TOP_PAD, 64 << 20) == 1;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (kept) {
        // A block below the mmap threshold comes from the heap and, freed, stays in it (the trim
        // threshold): later allocations reuse the advised range. Advice that fails changes
        // nothing.
        const std::size_t bytes = std::size_t(96) << 20, huge = std::size_t(2) << 20;
        if (void* p = std::malloc(bytes)) {
            const auto lo = (reinterpret_cast<std::uintptr_t>(p) + huge - 1) & ~(huge - 1);
            const auto hi = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(huge - 1);
            if (hi > lo)
                madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
            std::free(p);
        }
    }
#endif
    return kept;
#else
    return false;
#endif
}

} // namespace granvox
