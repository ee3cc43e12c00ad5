// cell_start[c] for c = 0..cells: the first index of `sorted_keys` (n keys in
// ascending order) whose key is c or more, a lower bound per thread. After a
// radix sort of cell keys, cell c's particles are [cell_start[c],
// cell_start[c + 1]). Used by the simulation's neighbour grid and the mesher's
// particle grid. Internal linkage: each .cu that includes it has its own copy.
#pragma once

#include <cstdint>

namespace arfluid::cuda {
namespace {

__global__ void cell_start_kernel(const uint32_t* sorted_keys, int n, int cells, uint32_t* cell_start) {
  const int c = blockIdx.x * blockDim.x + threadIdx.x;
  if (c > cells) return;
  int lo = 0, hi = n;
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (sorted_keys[mid] < static_cast<uint32_t>(c)) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  cell_start[c] = static_cast<uint32_t>(lo);
}

}  // namespace
}  // namespace arfluid::cuda
