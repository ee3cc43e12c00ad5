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
// One fast particle used to make the lists stale for everyone (the global
// test above fails). So each particle is also judged alone ("movers"): the
// lists hold a pair (i, j) while |x_i − x_i^L| + |x_j − x_j^L| ≤ m, so a
// particle that moved no more than m/2 from its list position can miss only
// neighbours that moved more than m/2, the movers. The pass that moves the
// particles (a relaxation, the contacts) marks, with a stamp, every cell a
// point within h of a mover's new position may fall in; the next pair pass
// reads a particle's list where it is no mover and its cell is not marked,
// and searches the grid (reach widened by the largest motion) for the rest.
// A list, complete, adds the same terms in the same order as the grid: the
// bits do not depend on which particles took which. Stamps: a relaxation
// marks with marks_stamp + 1 (it reads the marks of marks_stamp), which
// fold_relaxed_drift and start_contacts then make current; the contacts pass
// marks with the stamp start_contacts set, and the last relaxation that runs
// the contacts itself (relaxation_and_contacts) with marks_stamp + 1, which
// the fold after it makes current: the next substep's viscosity reads
// those. A cell counts as marked when its stamp is the current one
// or later: a later relaxation pass overwrites, while it runs, marks that its
// own reads need, and the later stamp keeps those cells marked (it only sends
// more particles to the grid). Older stamps are stale and ignored.
//
// The margin m is fixed, `list_margin` h (CudaOptions, 0.015 by default):
// thicker, every pass reads more entries (∝ (1 + m/h)³); thinner, more
// particles are movers. It used to follow the liquid (2.5 times the last
// substep's farthest motion, up to 0.3 h), so that one splashing particle
// widened every list; with the movers' marks a fixed margin is faster in
// the splash and the same in the calm (profiling/cuda.md, session 18).
#pragma once

#include <cstdint>

#include "cuda/sim/device_scene.hpp"
#include "cuda/sim/grid_search.cuh"

namespace arfluid::cuda::sim {

// close_count of a particle whose list overflowed: it searches the grid.
inline constexpr uint32_t kNoList = 0xffffffffu;

// How far the positions the next pass reads lie from the lists' and the grid's.
__device__ inline float list_drift(const DeviceTotals* totals) { return sqrtf(__uint_as_float(totals->drift2_bits)); }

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

// Whether a particle that moved |x − x^L|² = moved2 from where its list was made moved more than m/2.
__device__ inline bool is_mover(float moved2, float margin) { return 4.0f * moved2 > margin * margin; }

// Marks with `stamp` every cell that may hold a point within h of x: the
// cells (cell_along per axis, clamped as the grid clamps) of the box x ± h,
// widened by 1e-3 h for the rounding of x ± h.
__device__ inline void mark_mover_cells(const DeviceGrid& g, float3 x, float h, uint32_t stamp) {
  const float r = 1.001f * h;
  const int i0 = cell_along(x.x - r, g.origin[0], g.inv_cell_x, g.dims[0]);
  const int i1 = cell_along(x.x + r, g.origin[0], g.inv_cell_x, g.dims[0]);
  const int j0 = cell_along(x.y - r, g.origin[1], g.inv_cell_size, g.dims[1]);
  const int j1 = cell_along(x.y + r, g.origin[1], g.inv_cell_size, g.dims[1]);
  const int k0 = cell_along(x.z - r, g.origin[2], g.inv_cell_size, g.dims[2]);
  const int k1 = cell_along(x.z + r, g.origin[2], g.inv_cell_size, g.dims[2]);
  for (int k = k0; k <= k1; ++k) {
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) g.marks[i + g.dims[0] * (j + g.dims[1] * k)] = stamp;
    }
  }
}

// A pass that moved a particle moved2 from its list, to x: its cells marked with `stamp` if it is a mover.
__device__ inline void mark_if_mover(const DeviceGrid& g, const DeviceParams& c, const DeviceTotals* totals,
                                     float moved2, float3 x, uint32_t stamp) {
  if (c.close_lists != 0 && is_mover(moved2, totals->list_margin)) mark_mover_cells(g, x, c.h, stamp);
}

// Whether a cell's stamp marks it for the current stamp: that stamp or a later
// one (by their difference, so that the counter may wrap).
__device__ inline bool marked(uint32_t cell_stamp, uint32_t stamp) {
  return static_cast<int32_t>(cell_stamp - stamp) >= 0;
}

// Whether particle i's list holds every neighbour within h of x_i, the
// position the pass reads: all lists do (`all_fresh`), or i is no mover and
// no mover's marks reach its cell.
__device__ inline bool list_holds(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                                  const DeviceTotals* totals, bool all_fresh, int i, float3 xi) {
  if (all_fresh) return true;
  if (c.close_lists == 0) return false;
  const float3 off = xi - xyz(p.x_list[i]);
  if (is_mover(dot(off, off), totals->list_margin)) return false;
  return !marked(g.marks[linear_cell(g, xi)], totals->marks_stamp);
}

// list_holds, with the particles of a stale pass that search the grid
// counted (grid_particles, one atomic a warp of the calling lanes).
__device__ inline bool list_holds_counted(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                                          DeviceTotals* totals, bool all_fresh, int i, float3 xi) {
  const bool holds = list_holds(p, g, c, totals, all_fresh, i, xi);
  if (!all_fresh && c.close_lists != 0) {
    const uint32_t active = __activemask();
    const uint32_t searching = __ballot_sync(active, !holds);
    if (searching != 0 && (threadIdx.x & 31) == static_cast<uint32_t>(__ffs(active) - 1)) {
      atomicAdd(&totals->grid_particles, static_cast<unsigned long long>(__popc(searching)));
    }
  }
  return holds;
}

// Where entry k of particle i's list lives.
__device__ inline uint32_t close_slot(const DeviceParticles& p, int i, uint32_t k) {
  return k * static_cast<uint32_t>(p.n) + static_cast<uint32_t>(i);
}

// Calls f(j, x_j) for particle i's neighbours j ≠ i, x_j their positions in
// x: its list where `fresh` and it has one, else the grid's candidates
// within `reach` (the grid as the lists were made, the reach widened by the
// motion since) whose distance now is r_max or less (reach_bound2). So f
// meets every neighbour within r_max, and list entries a little beyond it
// (within the lists' margin and the motion since): f must add nothing for
// a pair past r_max (its weight 1 − r/h clamped at 0 does that), and does
// not test the distance itself (pair passes' bodies without a branch,
// clavet2005.cu). Both read four positions at a time (grid_search.cuh): a
// list its next four entries ahead too (visit_list_by_fours_ahead), the
// grid a row's run from one address (visit_run).
template <class F>
__device__ inline void for_each_close(const DeviceParticles& p, const DeviceGrid& g, int i, float3 xi, float reach,
                                      float r_max, bool fresh, const float4* x, F&& f) {
  const uint32_t count = fresh ? p.close_count[i] : kNoList;
  if (count != kNoList) {
    visit_list_by_fours_ahead(count, [&](uint32_t k) { return load(&p.close[close_slot(p, i, k)]); }, x, f);
    return;
  }
  for_each_candidate_within(g, xi, reach, r_max, x, [&](uint32_t j, float3 xj) {
    if (j != static_cast<uint32_t>(i)) f(j, xj);
  });
}

}  // namespace arfluid::cuda::sim
