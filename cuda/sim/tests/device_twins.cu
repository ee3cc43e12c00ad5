// Host calls of the device helpers (see device_twins.hpp).
#include "cuda/sim/tests/device_twins.hpp"

#include "cuda/sim/grid_search.cuh"
#include "cuda/sim/solid.cuh"
#include "cuda/sim/wall_weight.cuh"

namespace arfluid::cuda::sim::twins {

SdfResult sample_solid(const DeviceSolid& s, float x, float y, float z) {
  const float3 p = make_float3(x, y, z);
  const Sdf sdf = sample(s, p);
  const float3 v = velocity_at(s, p);
  return {sdf.distance, {sdf.normal.x, sdf.normal.y, sdf.normal.z}, {v.x, v.y, v.z}};
}

float4 wall_sums(const DeviceBoundaries& b, float h, float d) { return wall_at(b, h, d); }

float4 edge_sums(const DeviceBoundaries& b, float h, float d_a, float d_b) { return edge_at(b, h, d_a, d_b); }

uint32_t cell_index(const DeviceGrid& g, float x, float y, float z) { return linear_cell(g, make_float3(x, y, z)); }

}  // namespace arfluid::cuda::sim::twins
