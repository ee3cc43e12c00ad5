// Host calls of the device helpers (see device_twins.hpp).
#include "cuda/sim/tests/device_twins.hpp"

#include "cuda/cell_start.cuh"
#include "cuda/sim/contact_projection.cuh"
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

ContactResult resolve_contact_at(const DeviceBoundaries& b, const DeviceParams& c, const float x[3], const float v[3]) {
  float3 p = make_float3(x[0], x[1], x[2]), u = make_float3(v[0], v[1], v[2]);
  const bool touched = resolve_contact(p, u, b, c);
  return {{p.x, p.y, p.z}, {u.x, u.y, u.z}, touched, penetrates(p, b)};
}

namespace {

// The visitor for_each_candidate calls on the host (a host lambda would be
// called from its __host__ __device__ body).
struct Collect {
  std::vector<uint32_t>* out;
  __host__ __device__ void operator()(uint32_t j) const {
#ifndef __CUDA_ARCH__
    out->push_back(j);
#endif
  }
};

}  // namespace

std::vector<uint32_t> candidates(const DeviceGrid& g, float x, float y, float z, float reach) {
  std::vector<uint32_t> out;
  for_each_candidate(g, make_float3(x, y, z), reach, Collect{&out});
  return out;
}

uint32_t lower_bound_from(const std::vector<uint32_t>& sorted_keys, uint32_t key, uint32_t guess) {
  return arfluid::cuda::lower_bound_from(sorted_keys.data(), static_cast<int>(sorted_keys.size()), key, guess);
}

}  // namespace arfluid::cuda::sim::twins
