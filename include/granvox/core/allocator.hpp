/// @file allocator.hpp  Process-wide allocator setting for programs that call the sparse
/// factorisations many times.
///
/// Every linear-response call allocates and frees buffers of 0.1-10 MB (triplets, the factor,
/// its workspace). glibc serves such blocks by mmap or returns them to the system by trimming the
/// heap, so the next call faults every page in again; on the virtual machines this project runs
/// on a page fault costs microseconds, and for a 2D N = 256 packing that was 3/4 of the time of
/// linear response (1.9 ms against 0.46 ms; docs/BENCHMARKS.md). keep_freed_memory() makes glibc
/// keep freed memory in the process (mmap threshold 256 MiB, trim threshold 1 GiB, top pad
/// 64 MiB). It changes no result. A library does not change a process setting on its own: the
/// granvox CLI, benchmarks and examples call it first thing in main(); other programs may.
#pragma once

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace granvox {

/// Keeps freed heap memory in the process (glibc); a no-op elsewhere. Returns true if applied.
inline bool keep_freed_memory() {
#if defined(__GLIBC__)
    return mallopt(M_MMAP_THRESHOLD, 256 << 20) == 1 && mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1 &&
           mallopt(M_TOP_PAD, 64 << 20) == 1;
#else
    return false;
#endif
}

} // namespace granvox
