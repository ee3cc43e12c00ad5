// The device helpers of cuda/sim (solid.cuh, wall_weight.cuh, grid_search.cuh, contact_projection.cuh)
// called on the host, so tests can hold them against their CPU twins without a GPU.
#pragma once

#include <cstdint>
#include <vector>

#include <vector_types.h>

#include "cuda/sim/device_scene.hpp"

namespace arfluid::cuda::sim::twins {

struct SdfResult {
  float distance;
  float normal[3];
  float velocity[3];  // the solid's material velocity at the point
};

SdfResult sample_solid(const DeviceSolid& s, float x, float y, float z);
float4 wall_sums(const DeviceBoundaries& b, float h, float d);
float4 edge_sums(const DeviceBoundaries& b, float h, float d_a, float d_b);
uint32_t cell_index(const DeviceGrid& g, float x, float y, float z);
// The sorted indices for_each_candidate visits around (x, y, z), in its order.
std::vector<uint32_t> candidates(const DeviceGrid& g, float x, float y, float z, float reach);

// lower_bound_from (cell_start.cuh): the first index whose key is `key` or more, searched from `guess`.
uint32_t lower_bound_from(const std::vector<uint32_t>& sorted_keys, uint32_t key, uint32_t guess);

// resolve_contact (contact_projection.cuh) of a particle at x moving at v.
struct ContactResult {
  float x[3], v[3];
  bool touched, penetrates;
};
ContactResult resolve_contact_at(const DeviceBoundaries& b, const DeviceParams& c, const float x[3], const float v[3]);

}  // namespace arfluid::cuda::sim::twins
