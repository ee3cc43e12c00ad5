// Contact projection with friction and restitution on the device (see contacts.hpp).
#include "cuda/sim/contacts.hpp"

#include "cuda/cuda_check.hpp"
#include "cuda/sim/velocity_and_contact.cuh"

namespace arfluid::cuda::sim {

namespace {

constexpr int kBlock = 256;

// The pass's maxima start from zero, and the marks it makes become current.
__global__ void start_contacts_kernel(DeviceTotals* totals) {
  totals->speed2_bits = 0;
  totals->drift2_bits = 0;
  ++totals->marks_stamp;
}

__global__ void velocities_and_contacts_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b,
                                               float dt, DeviceTotals* totals) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  ContactTally t;
  if (i < p.n) t = velocity_and_contact(p, g, c, b, dt, totals, i, xyz(p.x_relaxed[i]), totals->marks_stamp);
  // drift2: the next substep's prediction reads the lists at x.
  add_contact_tally(totals, t, &totals->drift2_bits);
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
