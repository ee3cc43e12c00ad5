// The end of a substep on the device: the GPU twin of
// RecomputeVelocitiesAndResolveContacts (src/sim/contacts.hpp). Per particle:
// v = (x_relaxed − x)/Δt capped at max_speed, then the contact projection
// (two passes over solids and container faces: onto a skin of 10⁻³ spacing,
// the approaching normal velocity relative to the wall bounced by the
// restitution, the tangential part kept by 1 − friction), then the counts,
// the top speed, the NaN check and the farthest motion from the close lists
// (drift2; both maxima start from zero here) into `totals`, and the marks of
// the particles that moved far from their lists (close_lists.cuh, movers) on
// the grid `g`; x and v become the next substep's.
#pragma once

#include <cuda_runtime_api.h>

#include "cuda/sim/device_scene.hpp"

namespace arfluid::cuda::sim {

void velocities_and_contacts(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                             const DeviceBoundaries& b, float dt, DeviceTotals* totals, cudaStream_t stream);

}  // namespace arfluid::cuda::sim
