// The close lists (the GPU's twin of the CPU's close lists, in
// src/sim/clavet2005.hpp): after a substep's prediction the particles are
// sorted by the cells of their predicted positions, and the first density
// pass searches that grid and keeps, per particle, every neighbour within
// h + m, slot-major (close[k n + i], so a warp's reads of slot k are one
// coalesced line; particle-major lists measured slower, profiling/cuda.md).
// The later pair passes of the substep, and the next substep's viscosity and
// prediction (before its sort), read the lists instead of the ~200 grid
// candidates, while the lists still hold every pair within h: a pair missing
// from them was h + m apart and closed by at least m, so one of its two
// particles moved m/2 or more since the lists were made. Hence the test, on
// the device, of the largest such motion (drift2); a pass that finds it too
// large, and a particle whose list overflowed, search the grid as it was
// built with the reach widened by that motion. The list keeps the
// candidates' order (increasing sorted index, as the grid visits them), so
// the sums read from a list add the same non-zero terms in the same order as
// the grid search: the bits do not depend on which of the two a pass took.
//
// The margin follows the liquid: `list_margin_factor` (CudaOptions) times the
// farthest any particle moved from the previous lists over the last substep
// (its relaxation and contacts), between 0.08 h and 0.3 h. Too thin and the
// lists go stale (passes search the grid), too thick and every pass reads
// more entries (∝ (1 + m/h)³).
#pragma once

#include <cstdint>

#include "cuda/sim/device_scene.hpp"
#include "cuda/sim/grid_search.cuh"

namespace arfluid::cuda::sim {

// close_count of a particle whose list overflowed: it searches the grid.
inline constexpr uint32_t kNoList = 0xffffffffu;

// The margin's bounds, in h.
inline constexpr float kMinListMargin = 0.08f, kMaxListMargin = 0.3f;

// How far the positions the next pass reads lie from the lists' and the grid's.
__device__ inline float list_drift(const DeviceTotals* totals) { return sqrtf(__uint_as_float(totals->drift2_bits)); }

// m of the next lists, from how far the particles moved from the last ones (drift2).
__device__ inline float next_list_margin(const DeviceTotals* totals, const DeviceParams& c) {
  return fminf(fmaxf(c.list_margin_factor * list_drift(totals), kMinListMargin * c.h), kMaxListMargin * c.h);
}

// The lists hold every pair within h at the positions the passes now read.
__device__ inline bool lists_fresh(const DeviceTotals* totals, const DeviceParams& c) {
  return c.close_lists != 0 && 2.0f * list_drift(totals) <= totals->list_margin;
}

// A pass's freshness test, counted once per pass when stale (grid_passes).
__device__ inline bool lists_fresh_counted(DeviceTotals* totals, const DeviceParams& c) {
  const bool fresh = lists_fresh(totals, c);
  if (!fresh && c.close_lists != 0 && blockIdx.x == 0 && threadIdx.x == 0) atomicAdd(&totals->grid_passes, 1u);
  return fresh;
}

// Where entry k of particle i's list lives.
__device__ inline uint32_t close_slot(const DeviceParticles& p, int i, uint32_t k) {
  return k * static_cast<uint32_t>(p.n) + static_cast<uint32_t>(i);
}

// Calls f(j, x_j) for particle i's neighbours j ≠ i, x_j their positions in
// x: its list where `fresh` and it has one, else the grid's candidates within
// `reach`. Both read four neighbours ahead (visit_four, grid_search.cuh).
template <class F>
__device__ inline void for_each_close(const DeviceParticles& p, const DeviceGrid& g, int i, float3 xi, float reach,
                                      bool fresh, const float4* x, F&& f) {
  const uint32_t count = fresh ? p.close_count[i] : kNoList;
  if (count != kNoList) {
    visit_by_fours(0, count, [&](uint32_t k) { return load(&p.close[close_slot(p, i, k)]); }, x, f);
    return;
  }
  for_each_candidate_at(g, xi, reach, x, [&](uint32_t j, float3 xj) {
    if (j != static_cast<uint32_t>(i)) f(j, xj);
  });
}

}  // namespace arfluid::cuda::sim
