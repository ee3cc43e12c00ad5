// Signed distance and rigid velocity of a solid on the device: the GPU twin
// of sim::Solid::sample and velocity_at (src/sim/solid.hpp), same formulas.
#pragma once

#include "cuda/sim/device_scene.hpp"
#include "cuda/sim/vec3.cuh"

namespace arfluid::cuda::sim {

struct Sdf {
  float distance;  // signed: < 0 inside
  float3 normal;   // outward unit normal (world)
};

__host__ __device__ inline float sphere_sdf(float3 p, float r, float3& n) {
  const float len = norm(p);
  // At the centre every direction is the nearest way out; pick +z.
  n = len > 1e-12f ? (1.0f / len) * p : make_float3(0.0f, 0.0f, 1.0f);
  return len - r;
}

__host__ __device__ inline float box_sdf(float3 p, const float b[3], float3& n) {
  const float q[3] = {fabsf(p.x) - b[0], fabsf(p.y) - b[1], fabsf(p.z) - b[2]};
  const float sign[3] = {p.x < 0.0f ? -1.0f : 1.0f, p.y < 0.0f ? -1.0f : 1.0f, p.z < 0.0f ? -1.0f : 1.0f};
  const float3 outside = make_float3(fmaxf(q[0], 0.0f), fmaxf(q[1], 0.0f), fmaxf(q[2], 0.0f));
  const float out_len = norm(outside);
  if (out_len > 0.0f) {
    n = (1.0f / out_len) * make_float3(outside.x * sign[0], outside.y * sign[1], outside.z * sign[2]);
    return out_len;
  }
  // Inside: the nearest face is the axis of largest q (least negative).
  int a = 0;
  if (q[1] > q[a]) a = 1;
  if (q[2] > q[a]) a = 2;
  n = unit(a, sign[a]);
  return q[a];
}

__host__ __device__ inline Sdf sample(const DeviceSolid& s, float3 x) {
  const float3 d = x - make_float3(s.t[0], s.t[1], s.t[2]);
  // p = R^T (x − t)
  const float3 p = make_float3(s.R[0] * d.x + s.R[3] * d.y + s.R[6] * d.z, s.R[1] * d.x + s.R[4] * d.y + s.R[7] * d.z,
                               s.R[2] * d.x + s.R[5] * d.y + s.R[8] * d.z);
  float3 n = make_float3(0.0f, 0.0f, 1.0f);
  float distance = 0.0f;
  if (s.type == 0) {
    distance = sphere_sdf(p, s.radius, n);
  } else if (s.type == 2) {
    // Distance to the axis segment z in [-half_length, half_length], less the radius.
    const float3 axis_point = make_float3(0.0f, 0.0f, fminf(fmaxf(p.z, -s.half_length), s.half_length));
    distance = sphere_sdf(p - axis_point, s.radius, n);
  } else {
    distance = box_sdf(p, s.half_extents, n);
  }
  const float3 normal = make_float3(s.R[0] * n.x + s.R[1] * n.y + s.R[2] * n.z, s.R[3] * n.x + s.R[4] * n.y + s.R[5] * n.z,
                                    s.R[6] * n.x + s.R[7] * n.y + s.R[8] * n.z);
  return {distance, normal};
}

// Distance from x to the solid's centre, less its bounding radius (cheap rejection).
__host__ __device__ inline float bounding_gap(const DeviceSolid& s, float3 x) {
  return norm(x - make_float3(s.t[0], s.t[1], s.t[2])) - s.bounding_radius;
}

__host__ __device__ inline float3 velocity_at(const DeviceSolid& s, float3 x) {
  const float3 w = make_float3(s.angular_velocity[0], s.angular_velocity[1], s.angular_velocity[2]);
  return make_float3(s.linear_velocity[0], s.linear_velocity[1], s.linear_velocity[2]) +
         cross(w, x - make_float3(s.t[0], s.t[1], s.t[2]));
}

}  // namespace arfluid::cuda::sim
