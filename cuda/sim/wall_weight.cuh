// Harada 2007 wall weights on the device: the table lookups of
// sim::WallWeight (src/sim/wall_weight.hpp) and the walls a particle sees
// (for_each_wall of src/sim/clavet2005.cpp: container faces, their edges'
// double-counted overlap taken off, solids), same formulas.
#pragma once

#include "cuda/sim/device_scene.hpp"
#include "cuda/sim/solid.cuh"
#include "cuda/sim/vec3.cuh"

namespace arfluid::cuda::sim {

__host__ __device__ inline float4 lerp4(float4 a, float4 b, float w) {
  return make_float4(a.x + w * (b.x - a.x), a.y + w * (b.y - a.y), a.z + w * (b.z - a.z), a.w + w * (b.w - a.w));
}

// Z_wall, Z_wall_near, G_wall, G_wall_near at distance d; zero from h on.
__host__ __device__ inline float4 wall_at(const DeviceBoundaries& b, float h, float d) {
  if (d >= h) return make_float4(0.0f, 0.0f, 0.0f, 0.0f);
  const float f = fmaxf(d, 0.0f) * (static_cast<float>(b.wall_samples - 1) / h);
  const int i = min(static_cast<int>(f), b.wall_samples - 2);
  const float w = f - static_cast<float>(i);
  return lerp4(load(&b.wall_table[i]), load(&b.wall_table[i + 1]), w);
}

// The sums over the lattice behind both of two perpendicular walls (push along wall a's normal).
__host__ __device__ inline float4 edge_at(const DeviceBoundaries& b, float h, float d_a, float d_b) {
  if (d_a >= h || d_b >= h) return make_float4(0.0f, 0.0f, 0.0f, 0.0f);
  const int m = b.edge_samples;
  const float inv_step = static_cast<float>(m - 1) / h;
  const float fa = fmaxf(d_a, 0.0f) * inv_step, fb = fmaxf(d_b, 0.0f) * inv_step;
  const int ia = min(static_cast<int>(fa), m - 2), ib = min(static_cast<int>(fb), m - 2);
  const float wa = fa - static_cast<float>(ia), wb = fb - static_cast<float>(ib);
  const float4* e = b.edge_table;
  const float4 lo = lerp4(load(&e[ia * m + ib]), load(&e[ia * m + ib + 1]), wb);
  const float4 hi = lerp4(load(&e[(ia + 1) * m + ib]), load(&e[(ia + 1) * m + ib + 1]), wb);
  return make_float4((1 - wa) * lo.x + wa * hi.x, (1 - wa) * lo.y + wa * hi.y, (1 - wa) * lo.z + wa * hi.z,
                     (1 - wa) * lo.w + wa * hi.w);
}

// Calls f(z, n, a) for every wall within h of x, z its wall-weight sums, n the
// direction they push along (into the liquid for container faces, the outward
// normal for solids) and a = (1 + cos θ)(1 − d/h) the shape of its adhesion's
// pull (none for the edges' overlap), as the CPU's for_each_wall.
template <class F>
__device__ inline void for_each_wall(const DeviceBoundaries& b, float3 x, float h, float container_adhesion, F&& f) {
  const float inv_h = 1.0f / h;
  float d[3], sign[3];
  bool near[3];
  // Unrolled: the per-axis arrays stay in registers.
#pragma unroll
  for (int a = 0; a < 3; ++a) {
    const float xa = component(x, a);
    const float d_lo = xa - b.lo[a];
    const float d_hi = b.hi[a] - xa;
    // At most one face per axis is within h in any container wider than 2h.
    d[a] = fminf(d_lo, d_hi);
    sign[a] = d_lo <= d_hi ? 1.0f : -1.0f;
    near[a] = d[a] < h;
    if (d_lo < h) f(wall_at(b, h, d_lo), unit(a, 1.0f), container_adhesion * (1.0f - d_lo * inv_h));
    if (d_hi < h) f(wall_at(b, h, d_hi), unit(a, -1.0f), container_adhesion * (1.0f - d_hi * inv_h));
  }
#pragma unroll
  for (int a = 0; a < 3; ++a) {
#pragma unroll
    for (int c = a + 1; c < 3; ++c) {
      if (!near[a] || !near[c]) continue;
      const float4 ea = edge_at(b, h, d[a], d[c]), ec = edge_at(b, h, d[c], d[a]);
      f(make_float4(-ea.x, -ea.y, -ea.z, -ea.w), unit(a, sign[a]), 0.0f);
      f(make_float4(0.0f, 0.0f, -ec.z, -ec.w), unit(c, sign[c]), 0.0f);
    }
  }
  for (int s = 0; s < b.solid_count; ++s) {
    if (bounding_gap(b.solids[s], x) >= h) continue;
    const Sdf sdf = sample(b.solids[s], x);
    if (sdf.distance < h) {
      f(wall_at(b, h, sdf.distance), sdf.normal, b.solids[s].adhesion * (1.0f - fmaxf(sdf.distance, 0.0f) * inv_h));
    }
  }
}

}  // namespace arfluid::cuda::sim
