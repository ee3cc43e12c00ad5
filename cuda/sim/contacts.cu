// Contact projection with friction and restitution on the device (see contacts.hpp).
#include "cuda/sim/contacts.hpp"

#include "cuda/cuda_check.hpp"
#include "cuda/sim/close_lists.cuh"
#include "cuda/sim/contact_projection.cuh"
#include "cuda/sim/totals.cuh"

namespace arfluid::cuda::sim {

namespace {

constexpr int kBlock = 256;

__device__ inline bool finite3(float3 a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }

// The pass's maxima start from zero, and the marks it makes become current.
__global__ void start_contacts_kernel(DeviceTotals* totals) {
  totals->speed2_bits = 0;
  totals->drift2_bits = 0;
  ++totals->marks_stamp;
}

__global__ void velocities_and_contacts_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b,
                                               float dt, DeviceTotals* totals) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  uint32_t touched = 0, inside = 0, bad_id = 0xffffffffu;
  float speed2 = 0.0f, drift2 = 0.0f;
  if (i < p.n) {
    float3 x = xyz(p.x_relaxed[i]);
    float3 v = (1.0f / dt) * (x - xyz(p.x[i]));
    const float v2 = dot(v, v);
    if (v2 > c.max_speed * c.max_speed) v = (c.max_speed / sqrtf(v2)) * v;
    touched = resolve_contact(x, v, b, c) ? 1 : 0;
    inside = penetrates(x, b) ? 1 : 0;
    speed2 = dot(v, v);
    if (!finite3(x) || !finite3(v)) bad_id = p.id[i];
    p.x[i] = record(x);
    p.v[i] = record(v);
    const float3 off_list = x - xyz(p.x_list[i]);
    drift2 = dot(off_list, off_list);
    // The next substep's viscosity reads the lists at x (close_lists.cuh, movers).
    mark_if_mover(g, c, totals, drift2, x, totals->marks_stamp);
  }
  add_count(&totals->contacts, touched);
  add_count(&totals->penetrations, inside);
  max_float(&totals->speed2_bits, speed2);
  max_float(&totals->drift2_bits, drift2);  // the next substep's prediction reads the lists at x
  min_id(&totals->first_bad_id, bad_id);
}

}  // namespace

void velocities_and_contacts(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                             const DeviceBoundaries& b, float dt, DeviceTotals* totals, cudaStream_t stream) {
  start_contacts_kernel<<<1, 1, 0, stream>>>(totals);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
  velocities_and_contacts_kernel<<<(p.n + kBlock - 1) / kBlock, kBlock, 0, stream>>>(p, g, c, b, dt, totals);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

}  // namespace arfluid::cuda::sim
