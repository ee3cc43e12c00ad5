// Heap settings for a CPU Vulkan device (Mesa's lavapipe).
//
// lavapipe runs in our process and, for every frame, mallocs its binning
// memory (64 KiB blocks of triangle setup data, ~36 MB for a 200k-triangle
// liquid) and per-batch vertex arrays of ~200 KiB, and frees them all when the
// frame is rasterised. glibc's defaults hand that memory back to the kernel —
// the heap top above 128 KiB is trimmed, blocks over the mmap threshold are
// unmapped — so the next frame faults every page back in: ~7 000 page faults
// and about two thirds of the process's CPU per frame on a 2-core VM
// (profiling/render.md). Keeping freed memory in the heap makes the next
// frame reuse it. The setting is process-wide and only ever raises what the
// heap keeps; it is applied once, when a renderer picks a CPU device.
#pragma once

namespace arfluid::render {

// Sets glibc's trim and mmap thresholds and top pad so that memory freed every frame stays
// in the heap; a no-op on other C libraries. Returns whether all were set.
bool keep_freed_memory_in_heap() noexcept;

}  // namespace arfluid::render
