// Clavet, Beaudoin, Poulin 2005 on the device: the GPU twins of the passes of
// src/sim/clavet2005.hpp, one thread per particle in gather form (particle i
// reads the others and writes only its own result), so a run gives the same
// bits every time. The neighbours come from the close lists (close_lists.cuh)
// made by the first density pass on the grid sorted at the predicted
// positions (neighbour_grid.hpp), or from that grid with the reach widened by
// the motion since, read on the device, so every pair within h is seen
// without a round trip to the host.
#pragma once

#include <cuda_runtime_api.h>

#include "cuda/sim/device_scene.hpp"
#include "cuda/sim/neighbour_grid.hpp"

namespace arfluid::cuda::sim {

// Alg. 1 lines 2-8: v += Δt g − ½ Σ_j Δt (1 − q)(σ u + β u²) r̂ over approaching
// pairs (u = (v_i − v_j)·r̂ > 0), x_pred = x + Δt v; the neighbours at x from
// the last substep's lists and grid, before this substep's sort, whose keys
// (x_pred's cell, i) it writes (sort_particles_by_cell then skips its own
// pass over x_pred).
void viscosity_and_predict(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c, float dt,
                           DeviceTotals* totals, SortKeys keys, cudaStream_t stream);

// Alg. 2, first loop, at x_pred: ρ = Σ (1 − q)² + Z_wall, ρ_near = Σ (1 − q)³ + Z_wall_near,
// P = k (ρ − ρ0), P_near = k_near ρ_near. make_lists (the substep's first
// pass): also the close lists and x_list (close_lists.cuh); otherwise the
// neighbours come from the lists where they are still fresh.
void densities(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c, const DeviceBoundaries& b,
               DeviceTotals* totals, bool make_lists, cudaStream_t stream);

// Alg. 2, second loop: x_relaxed = x_pred
//   − ½ Δt² Σ_j [(P_i + P_j)(1 − q) + (P_near_i + P_near_j)(1 − q)²] r̂_ij
//   + Δt² Σ_walls [P_i G_wall + P_near_i G_wall_near] n_wall.
// relaxed_drift2 ← max |x_relaxed − x_list|².
void relaxation_displacements(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                              const DeviceBoundaries& b, float dt, DeviceTotals* totals, cudaStream_t stream);

// The substep's last relaxation pass (of strength relaxation_dt) and then
// velocities_and_contacts (contacts.hpp, substep dt) in the same thread, one
// launch where there were two; drift2, the counts and the top speed end as
// velocities_and_contacts leaves them, and the current marks are those of
// the particles the final positions make movers (the two kernels also leave
// the relaxation's, which nothing after it needs). x_relaxed is not written.
void relaxation_and_contacts(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                             const DeviceBoundaries& b, float relaxation_dt, float dt, DeviceTotals* totals,
                             cudaStream_t stream);

// Whether the current device and this build's solver kernels are both of
// compute capability 9.0 or later, where the waits of programmatic launches
// exist (cuda/launch.cuh).
bool programmatic_launch_available();

// After the sort, before the pass that makes the lists: list_margin ← the
// margin of the lists about to be made, the drifts and the top speed
// (relaxation_and_contacts takes its maximum) zeroed.
void start_lists(DeviceTotals* totals, const DeviceParams& c, cudaStream_t stream);

// Before a further relaxation pass of the substep (which reads x_pred, the
// caller having swapped in the last pass's x_relaxed): drift2 ← relaxed_drift2,
// which says whether the lists still hold and how far a grid search must reach.
void fold_relaxed_drift(DeviceTotals* totals, const DeviceParams& c, cudaStream_t stream);

}  // namespace arfluid::cuda::sim
