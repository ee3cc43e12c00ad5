// Clavet, Beaudoin, Poulin 2005 on the device: the GPU twins of the passes of
// src/sim/clavet2005.hpp, one thread per particle in gather form (particle i
// reads the others and writes only its own result), so a run gives the same
// bits every time. The neighbours are searched on the cell grid built at the
// substep's start positions x (neighbour_grid.hpp); the passes at the
// predicted positions widen their reach by the prediction's largest drift,
// read on the device, so every pair within h is seen without a rebuild test
// or a round trip to the host. The substep's first density pass also keeps
// each particle's close list, which the later passes read (close_lists.cuh).
#pragma once

#include <cuda_runtime_api.h>

#include "cuda/sim/device_scene.hpp"

namespace arfluid::cuda::sim {

// Alg. 1 lines 2-8: v += Δt g − ½ Σ_j Δt (1 − q)(σ u + β u²) r̂ over approaching
// pairs (u = (v_i − v_j)·r̂ > 0), x_pred = x + Δt v; drift2 ← max |x_pred − x|².
void viscosity_and_predict(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c, float dt,
                           DeviceTotals* totals, cudaStream_t stream);

// Alg. 2, first loop, at x_pred: ρ = Σ (1 − q)² + Z_wall, ρ_near = Σ (1 − q)³ + Z_wall_near,
// P = k (ρ − ρ0), P_near = k_near ρ_near. make_lists (the substep's first
// pass): also the close lists and x_list (close_lists.cuh); otherwise the
// neighbours come from the lists where they are still fresh.
void densities(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c, const DeviceBoundaries& b,
               const DeviceTotals* totals, bool make_lists, cudaStream_t stream);

// Alg. 2, second loop: x_relaxed = x_pred
//   − ½ Δt² Σ_j [(P_i + P_j)(1 − q) + (P_near_i + P_near_j)(1 − q)²] r̂_ij
//   + Δt² Σ_walls [P_i G_wall + P_near_i G_wall_near] n_wall.
// relaxed_drift2 ← max |x_relaxed − x|², relaxed_list_drift2 ← max |x_relaxed − x_list|².
void relaxation_displacements(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                              const DeviceBoundaries& b, float dt, DeviceTotals* totals, cudaStream_t stream);

// At a substep's start: last_list_drift2 ← the last substep's farthest motion
// from its lists (it sets this substep's margin), and the drifts zeroed.
void start_substep_drift(DeviceTotals* totals, cudaStream_t stream);

// Before a further relaxation pass of the substep (which reads x_pred, the
// caller having swapped in the last pass's x_relaxed): drift2 ← max(drift2,
// relaxed_drift2), so the passes' grid search reaches as far as the particles went,
// and list_drift2 ← relaxed_list_drift2, which says whether the lists still hold.
void fold_relaxed_drift(DeviceTotals* totals, cudaStream_t stream);

}  // namespace arfluid::cuda::sim
