// The cache-line size that hot shared fields are laid out against.
//
// Fields written by one thread and read by another go on their own 64-byte line
// (x86-64 and most ARM cores) so a writer does not invalidate its neighbours'
// lines: the "keep them apart" half of Filament's hot-field rule.
#pragma once

#include <cstddef>

namespace arfluid {

inline constexpr std::size_t kCacheLineBytes = 64;

}  // namespace arfluid
