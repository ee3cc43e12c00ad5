// Floats as unsigned keys in the same order (-0 just below +0; NaN not
// ordered), so a box can be reduced with integer atomicMax: integer min and
// max give the same result whatever order the blocks add theirs, the one
// deterministic way to reduce across blocks in one pass. Host and device, so
// the twin test checks the order without a GPU.
#pragma once

#include <cstdint>
#include <cstring>

#include <cuda_runtime_api.h>

namespace arfluid::cuda::mesh {

__host__ __device__ inline uint32_t float_key(float f) {
#ifdef __CUDA_ARCH__
  const uint32_t u = __float_as_uint(f);
#else
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
#endif
  // Negatives: all bits flipped (larger magnitude, smaller key); positives: the sign bit set.
  return u & 0x80000000u ? ~u : u | 0x80000000u;
}

__host__ __device__ inline float key_float(uint32_t key) {
  const uint32_t u = key & 0x80000000u ? key & 0x7fffffffu : ~key;
#ifdef __CUDA_ARCH__
  return __uint_as_float(u);
#else
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
#endif
}

}  // namespace arfluid::cuda::mesh
