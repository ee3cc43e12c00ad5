// Candidates of a fixed-radius search on the device grid: the GPU twin of
// NeighbourGrid::cell_of and for_each_near (src/sim/neighbour_grid.hpp).
#pragma once

#include "cuda/sim/device_scene.hpp"
#include "cuda/sim/vec3.cuh"

namespace arfluid::cuda::sim {

// The cell holding coordinate f along an axis, clamped into the grid (NaN goes to 0).
__host__ __device__ inline int cell_along(float x, float origin, float inv_cell, int dims) {
  const float f = (x - origin) * inv_cell;
  return f >= 0.0f ? (f < static_cast<float>(dims) ? static_cast<int>(f) : dims - 1) : 0;
}

__host__ __device__ inline uint32_t linear_cell(const DeviceGrid& g, float3 p) {
  const int i = cell_along(p.x, g.origin[0], g.inv_cell_size, g.dims[0]);
  const int j = cell_along(p.y, g.origin[1], g.inv_cell_size, g.dims[1]);
  const int k = cell_along(p.z, g.origin[2], g.inv_cell_size, g.dims[2]);
  return static_cast<uint32_t>(i + g.dims[0] * (j + g.dims[1] * k));
}

// Calls f(j) for every sorted particle index j in the cells overlapping the
// cube of half-size `reach` around p: rows by increasing k, j, each row of
// cells one contiguous index range, indices increasing within it.
template <class F>
__device__ inline void for_each_candidate(const DeviceGrid& g, float3 p, float reach, F&& f) {
  const int i0 = cell_along(p.x - reach, g.origin[0], g.inv_cell_size, g.dims[0]);
  const int i1 = cell_along(p.x + reach, g.origin[0], g.inv_cell_size, g.dims[0]);
  const int j0 = cell_along(p.y - reach, g.origin[1], g.inv_cell_size, g.dims[1]);
  const int j1 = cell_along(p.y + reach, g.origin[1], g.inv_cell_size, g.dims[1]);
  const int k0 = cell_along(p.z - reach, g.origin[2], g.inv_cell_size, g.dims[2]);
  const int k1 = cell_along(p.z + reach, g.origin[2], g.inv_cell_size, g.dims[2]);
  for (int k = k0; k <= k1; ++k) {
    for (int j = j0; j <= j1; ++j) {
      const int row = g.dims[0] * (j + g.dims[1] * k);
      const uint32_t begin = load(&g.cell_start[row + i0]), end = load(&g.cell_start[row + i1 + 1]);
      for (uint32_t s = begin; s < end; ++s) f(s);
    }
  }
}

}  // namespace arfluid::cuda::sim
