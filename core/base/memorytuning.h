#pragma once

namespace ls {

// glibc malloc, by default, returns freed memory above 128 KiB to the kernel at once (large
// blocks are mmap'ed and unmapped, the heap top is trimmed) and page-faults it back in on the
// next allocation of that size. Tensors and software-GL buffers are allocated and freed again
// for every layer and every frame, so a tenth of the CPU time went to page faults. This keeps
// freed memory for reuse instead: mmap threshold 64 MiB, trim threshold 128 MiB, top pad
// 16 MiB (60 s of reference-config generation 1.42 -> 0.92 s; the 3D view's paints faster).
// The cost: up to ~128 MiB of freed memory stays mapped in the process.
//
// Call once at the top of main() (listener-cli, listener-studio). Skipped, returning false,
// when GLIBC_TUNABLES sets malloc tunables (the user's choice wins); true once applied.
bool tuneAllocator();

}  // namespace ls

namespace ls {

// Returns the free pages of the heap to the kernel now (malloc_trim): after a one-off peak
// (decoding a long clip, parsing a large JSON track) whose memory tuneAllocator would otherwise
// keep mapped. Cheap; call between phases, not in loops.
void releaseFreeMemory();

}  // namespace ls
