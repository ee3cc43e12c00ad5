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
  const int i = cell_along(p.x, g.origin[0], g.inv_cell_x, g.dims[0]);
  const int j = cell_along(p.y, g.origin[1], g.inv_cell_size, g.dims[1]);
  const int k = cell_along(p.z, g.origin[2], g.inv_cell_size, g.dims[2]);
  return static_cast<uint32_t>(i + g.dims[0] * (j + g.dims[1] * k));
}

// Distance along an axis from x to the slab of cell k (zero inside it); the
// grid's first and last cells also hold whatever lies beyond the grid
// (cell_along clamps), so their slabs run on to infinity.
__host__ __device__ inline float gap_to_cell(float x, float origin, float cell, int k, int dims) {
  const float lo = k == 0 ? -INFINITY : origin + static_cast<float>(k) * cell;
  const float hi = k == dims - 1 ? INFINITY : origin + static_cast<float>(k + 1) * cell;
  return fmaxf(fmaxf(lo - x, x - hi), 0.0f);
}

// √across2, the half-width of a row's search. On the device the hardware
// approximation (within 2 ulp): the slack of 1e-4 cell in the reach covers
// it, and a cell it adds or drops at a row's end holds no point within
// reach, so every pass sees the same pairs in the same order (the same
// bits); IEEE sqrtf was about eight instructions a row (at 1 M particles the
// list-making pass 0.412 against 0.415 ms, profiling/cuda.md, session 23).
__host__ __device__ inline float row_half_width(float across2) { return approx_sqrt(across2); }

// Calls f(begin, end) for every row of cells that may hold a point within
// `reach` of p, its candidates being the sorted indices begin ≤ j < end: rows
// by increasing k, j, each row of cells one contiguous index range. A row
// (j, k) is searched only along the x-extent of the ball of radius `reach`
// where it crosses that row's slab, so the corners of the cube of cells
// around p are skipped (they lie beyond reach; a slack of 1e-4 of a cell
// covers the rounding of the slabs' bounds against cell_along's).
template <class F>
__host__ __device__ inline void for_each_candidate_row(const DeviceGrid& g, float3 p, float reach, F&& f) {
  const float cell = 1.0f / g.inv_cell_size, slack = 1e-4f * cell;
  const float reach2 = (reach + slack) * (reach + slack);
  const int j0 = cell_along(p.y - reach, g.origin[1], g.inv_cell_size, g.dims[1]);
  const int j1 = cell_along(p.y + reach, g.origin[1], g.inv_cell_size, g.dims[1]);
  const int k0 = cell_along(p.z - reach, g.origin[2], g.inv_cell_size, g.dims[2]);
  const int k1 = cell_along(p.z + reach, g.origin[2], g.inv_cell_size, g.dims[2]);
  for (int k = k0; k <= k1; ++k) {
    const float dz = gap_to_cell(p.z, g.origin[2], cell, k, g.dims[2]);
    for (int j = j0; j <= j1; ++j) {
      const float dy = gap_to_cell(p.y, g.origin[1], cell, j, g.dims[1]);
      const float across2 = reach2 - dy * dy - dz * dz;
      if (across2 < 0.0f) continue;
      const float half = row_half_width(across2);
      const int i0 = cell_along(p.x - half, g.origin[0], g.inv_cell_x, g.dims[0]);
      const int i1 = cell_along(p.x + half, g.origin[0], g.inv_cell_x, g.dims[0]);
      const int row = g.dims[0] * (j + g.dims[1] * k);
      f(load(&g.cell_start[row + i0]), load(&g.cell_start[row + i1 + 1]));
    }
  }
}

// Calls f(j) for every candidate j of for_each_candidate_row, in its order.
template <class F>
__host__ __device__ inline void for_each_candidate(const DeviceGrid& g, float3 p, float reach, F&& f) {
  for_each_candidate_row(g, p, reach, [&](uint32_t begin, uint32_t end) {
    for (uint32_t s = begin; s < end; ++s) f(s);
  });
}

// Loads of a pass's neighbours four at a time: their four positions (x, y, z
// of x[j]) are read before f(j, x_j) runs for any of them, so that a thread
// has four loads in flight where one at a time it waited on each (the pair
// passes are bound by that wait, profiling/cuda.md, session 15). The same j,
// in the same order, as one at a time.
template <class F>
__device__ inline void visit_four(const uint32_t (&j)[4], const float4* x, F&& f) {
  float3 xj[4];
#pragma unroll
  for (int u = 0; u < 4; ++u) xj[u] = xyz(load(&x[j[u]]));
#pragma unroll
  for (int u = 0; u < 4; ++u) f(j[u], xj[u]);
}

// f(j, x_j) for j = index(0), ..., index(count − 1), in that order, over a
// list whose entries index(k) are loads themselves: four at a time
// (visit_four), the next four entries read before the current four's
// positions are waited on, so that a group of four waits on one round trip
// instead of two, and the rest one by one. Four more registers: at 1 M
// particles the viscosity and densities passes gain 0.006–0.009 ms at their
// 48; the relaxation, which spills at 48, only with more registers
// (kRelaxationWideBlocks, clavet2005.cu; profiling/cuda.md, session 21).
template <class Index, class F>
__device__ inline void visit_list_by_fours_ahead(uint32_t count, Index&& index, const float4* x, F&& f) {
  uint32_t k = 0;
  if (count >= 4) {
    uint32_t next[4] = {index(0), index(1), index(2), index(3)};
    for (k = 4; k + 4 <= count; k += 4) {
      const uint32_t now[4] = {next[0], next[1], next[2], next[3]};
#pragma unroll
      for (int u = 0; u < 4; ++u) next[u] = index(k + u);
      visit_four(now, x, f);
    }
    visit_four(next, x, f);
  }
  for (; k < count; ++k) {
    const uint32_t j = index(k);
    f(j, xyz(load(&x[j])));
  }
}

// f(j, x_j) for the run of indices begin ≤ j < end, in that order, four
// loads at a time from one address and its offsets (as four 32-bit indices,
// visit_four, each load took an address computation of its own: at 1 M
// particles the list-making pass 0.433 against 0.471 ms, profiling/cuda.md,
// session 22), the rest one by one.
template <class F>
__device__ inline void visit_run(uint32_t begin, uint32_t end, const float4* x, F&& f) {
  uint32_t k = begin;
  for (; k + 4 <= end; k += 4) {
    const float4* run = x + k;
    float3 xj[4];
#pragma unroll
    for (int u = 0; u < 4; ++u) xj[u] = xyz(load(run + u));
#pragma unroll
    for (int u = 0; u < 4; ++u) f(k + u, xj[u]);
  }
  for (; k < end; ++k) f(k, xyz(load(x + k)));
}

// f(j, x_j) for every candidate j of for_each_candidate, in its order, the
// positions read four at a time (visit_run).
template <class F>
__device__ inline void for_each_candidate_at(const DeviceGrid& g, float3 p, float reach, const float4* x, F&& f) {
  for_each_candidate_row(g, p, reach, [&](uint32_t begin, uint32_t end) { visit_run(begin, end, x, f); });
}

// The squared bound past which a pair adds nothing to any pass: r_max
// widened by 1e-5, so that no pair a term would count lies past it
// (beyond(), below).
__host__ __device__ inline float reach_bound2(float r_max) {
  const float bound = r_max * (1.0f + 1e-5f);
  return bound * bound;
}

// Whether a pair d = x_j − p lies farther than r_max, by its squared distance
// before any square root, against reach_bound2: the bound is widened by 1e-5
// so that no pair a term would count is taken as beyond, and the sums and the
// lists are the same bits as without the test.
__host__ __device__ inline bool beyond(float3 d, float r_max) { return dot(d, d) > reach_bound2(r_max); }

// for_each_candidate_at's candidates within r_max of p (not beyond()), in its order.
template <class F>
__device__ inline void for_each_candidate_within(const DeviceGrid& g, float3 p, float reach, float r_max,
                                                 const float4* x, F&& f) {
  for_each_candidate_at(g, p, reach, x, [&](uint32_t j, float3 xj) {
    if (!beyond(xj - p, r_max)) f(j, xj);
  });
}

}  // namespace arfluid::cuda::sim
