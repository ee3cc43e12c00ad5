// The Clavet 2005 passes as CUDA kernels (see clavet2005.hpp).
#include "cuda/sim/clavet2005.hpp"

#include "cuda/cuda_check.hpp"
#include "cuda/sim/grid_search.cuh"
#include "cuda/sim/totals.cuh"
#include "cuda/sim/wall_weight.cuh"

namespace arfluid::cuda::sim {

namespace {

constexpr int kBlock = 128;
// Two particles closer than this (relative to h) have no usable direction; they
// are pushed apart along ±z by index order, the same from both sides (as on the CPU).
constexpr float kMinSeparation = 1e-5f;

int blocks(int n) { return (n + kBlock - 1) / kBlock; }

__device__ inline float3 unit_or_z(float3 d, float r, float min_r, uint32_t j, uint32_t i) {
  if (r > min_r) return (1.0f / r) * d;
  return make_float3(0.0f, 0.0f, j > i ? 1.0f : -1.0f);
}

// How far beyond h the passes at x_pred look: the prediction's largest drift
// from the positions the grid was built at.
__device__ inline float drift_reach(const DeviceTotals* totals) {
  return sqrtf(__uint_as_float(totals->drift2_bits));
}

__global__ void viscosity_and_predict_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, float dt,
                                             DeviceTotals* totals) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  float drift2 = 0.0f;
  if (i < p.n) {
    const float3 xi = xyz(p.x[i]), vi = xyz(p.v[i]);
    float3 dv = make_float3(0.0f, 0.0f, 0.0f);
    if (c.viscosity_linear > 0.0f || c.viscosity_quadratic > 0.0f) {
      const float half_dt = 0.5f * dt;
      for_each_candidate(g, xi, c.h, [&](uint32_t j) {
        if (j == static_cast<uint32_t>(i)) return;
        const float3 d = xyz(__ldg(&p.x[j])) - xi;
        const float r = norm(d);
        const float w = fmaxf(1.0f - r * c.inv_h, 0.0f);
        if (w == 0.0f) return;
        const float3 e = unit_or_z(d, r, kMinSeparation * c.h, j, static_cast<uint32_t>(i));
        // Inward-only: separating pairs (u < 0) feel no viscosity.
        const float u = fmaxf(dot(vi - xyz(__ldg(&p.v[j])), e), 0.0f);
        dv -= (half_dt * w * (c.viscosity_linear * u + c.viscosity_quadratic * u * u)) * e;
      });
    }
    const float3 v_new = vi + dv + dt * make_float3(c.gravity[0], c.gravity[1], c.gravity[2]);
    const float3 x_new = xi + dt * v_new;
    p.x_pred[i] = record(x_new);
    const float3 moved = x_new - xi;
    drift2 = dot(moved, moved);
  }
  max_float(&totals->drift2_bits, drift2);
}

__global__ void densities_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b,
                                 const DeviceTotals* totals) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= p.n) return;
  const float3 xi = xyz(p.x_pred[i]);
  float rho = 0.0f, rho_near = 0.0f;
  for_each_candidate(g, xi, c.h + drift_reach(totals), [&](uint32_t j) {
    if (j == static_cast<uint32_t>(i)) return;
    const float3 d = xyz(__ldg(&p.x_pred[j])) - xi;
    const float w = fmaxf(1.0f - norm(d) * c.inv_h, 0.0f);
    rho += w * w;
    rho_near += w * w * w;
  });
  for_each_wall(b, xi, c.h, [&](float4 z, float3) {
    rho += z.x;
    rho_near += z.y;
  });
  p.density[i] = rho;
  p.near_density[i] = rho_near;
  p.pressure[i] = c.stiffness * (rho - c.pressure_density);
  p.near_pressure[i] = c.near_stiffness * rho_near;
}

__global__ void relaxation_displacements_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b,
                                                float dt, DeviceTotals* totals) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  float moved2 = 0.0f;
  if (i < p.n) {
  const float3 xi = xyz(p.x_pred[i]);
  const float Pi = p.pressure[i], Pni = p.near_pressure[i];
  const float half_dt2 = 0.5f * dt * dt;
  float3 dx = make_float3(0.0f, 0.0f, 0.0f);
  for_each_candidate(g, xi, c.h + drift_reach(totals), [&](uint32_t j) {
    if (j == static_cast<uint32_t>(i)) return;
    const float3 d = xyz(__ldg(&p.x_pred[j])) - xi;
    const float r = norm(d);
    const float w = fmaxf(1.0f - r * c.inv_h, 0.0f);
    if (w == 0.0f) return;
    const float3 e = unit_or_z(d, r, kMinSeparation * c.h, j, static_cast<uint32_t>(i));
    const float push = half_dt2 * ((Pi + __ldg(&p.pressure[j])) * w + (Pni + __ldg(&p.near_pressure[j])) * w * w);
    dx -= push * e;
  });
  // The gradient of the pairs' energy (the particle's own P), as on the CPU (src/sim/README.md).
  for_each_wall(b, xi, c.h, [&](float4 z, float3 n) { dx += (half_dt2 * (Pi * z.z + Pni * z.w)) * n; });
  p.x_relaxed[i] = record(xi + dx);
  const float3 moved = xi + dx - xyz(p.x[i]);
  moved2 = dot(moved, moved);
  }
  // Its own field: this kernel's search reads drift2.
  max_float(&totals->relaxed_drift2_bits, moved2);
}

__global__ void fold_relaxed_drift_kernel(DeviceTotals* totals) {
  totals->drift2_bits = max(totals->drift2_bits, totals->relaxed_drift2_bits);  // non-negative floats order as their bits
}

}  // namespace

void viscosity_and_predict(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c, float dt,
                           DeviceTotals* totals, cudaStream_t stream) {
  viscosity_and_predict_kernel<<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, dt, totals);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

void densities(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c, const DeviceBoundaries& b,
               const DeviceTotals* totals, cudaStream_t stream) {
  densities_kernel<<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, totals);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

void relaxation_displacements(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                              const DeviceBoundaries& b, float dt, DeviceTotals* totals, cudaStream_t stream) {
  relaxation_displacements_kernel<<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, dt, totals);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

void fold_relaxed_drift(DeviceTotals* totals, cudaStream_t stream) {
  fold_relaxed_drift_kernel<<<1, 1, 0, stream>>>(totals);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

}  // namespace arfluid::cuda::sim
