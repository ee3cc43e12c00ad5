// See cpu_device_heap.hpp.
#include "render/cpu_device_heap.hpp"

#include <cstdlib>  // defines __GLIBC__ when the C library is glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace arfluid::render {

bool keep_freed_memory_in_heap() noexcept {
#if defined(__GLIBC__)
  // Allocations under 1 MiB (lavapipe's per-frame blocks and vertex arrays)
  // come from the heap instead of mappings of their own; up to 256 MiB of
  // free heap top is kept instead of being returned. The top pad matters for
  // the driver's threads: their arenas grow in extra 64 MiB heaps, and glibc
  // unmaps such a heap as soon as it is empty unless the pad asks to keep that
  // much (it only reserves address space; pages are touched when used).
  constexpr int kMmapThresholdBytes = 1 << 20;
  constexpr int kTrimThresholdBytes = 256 << 20;
  constexpr int kTopPadBytes = 64 << 20;
  const bool mmap_set = mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes) == 1;
  const bool trim_set = mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes) == 1;
  const bool pad_set = mallopt(M_TOP_PAD, kTopPadBytes) == 1;
  return mmap_set && trim_set && pad_set;
#else
  return false;
#endif
}

}  // namespace arfluid::render
