// Reductions into DeviceTotals: each warp combines its lanes first (one atomic
// per warp), and only integer atomics are used (a max of non-negative floats
// is the max of their bit patterns), so the totals do not depend on the order
// the warps run in. Every lane of the warp must call these (inactive lanes
// with the neutral value).
#pragma once

#include <cstdint>

#include "cuda/sim/device_scene.hpp"

namespace arfluid::cuda::sim {

__device__ inline void add_count(unsigned long long* total, uint32_t mine) {
  const uint32_t warp = __reduce_add_sync(0xffffffffu, mine);
  if ((threadIdx.x & 31) == 0 && warp != 0) atomicAdd(total, static_cast<unsigned long long>(warp));
}

// `mine` ≥ 0 (or NaN, which stays visible as the largest pattern).
__device__ inline void max_float(uint32_t* total_bits, float mine) {
  const uint32_t warp = __reduce_max_sync(0xffffffffu, __float_as_uint(mine));
  if ((threadIdx.x & 31) == 0) atomicMax(total_bits, warp);
}

__device__ inline void min_id(uint32_t* total, uint32_t mine) {
  const uint32_t warp = __reduce_min_sync(0xffffffffu, mine);
  if ((threadIdx.x & 31) == 0 && warp != 0xffffffffu) atomicMin(total, warp);
}

}  // namespace arfluid::cuda::sim
