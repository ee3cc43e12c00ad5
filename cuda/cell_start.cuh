// cell_start[c] for c = 0..cells: the first index of `sorted_keys` (n keys in
// ascending order) whose key is c or more, a lower bound per thread. After a
// radix sort of cell keys, cell c's particles are [cell_start[c],
// cell_start[c + 1]). The mesher's particle grid takes it; the simulation's
// neighbour grid, re-sorted every substep, takes cell_start_from_last_kernel
// below, which searches from the last sort's starts. Internal linkage: each
// .cu that includes it has its own copy.
#pragma once

#include <cstdint>

namespace arfluid::cuda {
namespace {

// The first index in [lo, hi] of `sorted_keys` whose key is `key` or more,
// given that the keys before lo are less and the key at hi (or hi = n) is not.
__host__ __device__ inline int lower_bound_between(const uint32_t* sorted_keys, int lo, int hi, uint32_t key) {
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (sorted_keys[mid] < key) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return lo;
}

__global__ void cell_start_kernel(const uint32_t* sorted_keys, int n, int cells, uint32_t* cell_start) {
  const int c = blockIdx.x * blockDim.x + threadIdx.x;
  if (c > cells) return;
  cell_start[c] = static_cast<uint32_t>(lower_bound_between(sorted_keys, 0, n, static_cast<uint32_t>(c)));
}

// The first index of `sorted_keys` (n keys in ascending order) whose key is
// `key` or more, as the binary search above finds it, searched outward from
// `guess` (any value; clamped to [0, n]): a gallop away from it, doubling
// its step, until it brackets the answer, then lower_bound_between. With the
// guess a few places off, a few loads instead of log2 n. The answer does not
// depend on the guess.
__host__ __device__ inline uint32_t lower_bound_from(const uint32_t* sorted_keys, int n, uint32_t key,
                                                     uint32_t guess) {
  const int g = guess < static_cast<uint32_t>(n) ? static_cast<int>(guess) : n;
  // The answer lies in [lo, hi]: sorted_keys[lo − 1] < key (or lo = 0), sorted_keys[hi] ≥ key (or hi = n).
  int lo = 0, hi = n;
  if (g > 0 && sorted_keys[g - 1] >= key) {
    hi = g - 1;
    for (int step = 1; hi > 0; step *= 2) {
      const int probe = hi > step ? hi - step : 0;
      if (sorted_keys[probe] < key) {
        lo = probe + 1;
        break;
      }
      hi = probe;
    }
  } else {
    lo = g;
    for (int step = 1; lo < n; step *= 2) {
      const int probe = n - 1 - lo >= step - 1 ? lo + step - 1 : n - 1;
      if (sorted_keys[probe] >= key) {
        hi = probe;
        break;
      }
      lo = probe + 1;
    }
  }
  return static_cast<uint32_t>(lower_bound_between(sorted_keys, lo, hi, key));
}

// cell_start_kernel's result from the starts the last sort left in
// cell_start (the simulation's grid, whose particles move a few hundredths of
// a cell a substep, so that each start moves by a few places).
__global__ void cell_start_from_last_kernel(const uint32_t* sorted_keys, int n, int cells, uint32_t* cell_start) {
  const int c = blockIdx.x * blockDim.x + threadIdx.x;
  if (c > cells) return;
  cell_start[c] = lower_bound_from(sorted_keys, n, static_cast<uint32_t>(c), cell_start[c]);
}

}  // namespace
}  // namespace arfluid::cuda
