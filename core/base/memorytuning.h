#pragma once

namespace ls {

// Keeps freed memory in the process for reuse instead of returning it to the kernel at once
// (glibc malloc: mmap threshold 64 MiB, trim threshold 128 MiB, top pad 16 MiB), so tensors and
// software-GL buffers freed and allocated again every layer and frame do not page-fault back
// in. Up to ~128 MiB of freed memory stays mapped. Why and the figures: docs/model.md,
// "Benchmark".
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
