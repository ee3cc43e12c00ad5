// The contact projection of one particle, on the device and (for the twin
// test, cuda/sim/tests/) on the host: the CPU's resolve_contact
// (src/sim/contacts.cpp), step for step. Two passes over the solids and the
// container's faces (onto a skin of 10⁻³ spacing, the approaching normal
// velocity relative to the wall bounced by the restitution, the tangential
// part kept by 1 − friction), then the slide along the walls of a particle a
// solid still pins against them.
#pragma once

#include "cuda/sim/device_scene.hpp"
#include "cuda/sim/solid.cuh"
#include "cuda/sim/vec3.cuh"

namespace arfluid::cuda::sim {

__host__ __device__ inline float3 respond(float3 v, float3 v_wall, float3 n, const DeviceParams& c) {
  const float3 rel = v - v_wall;
  const float vn = dot(rel, n);
  const float3 tangential = rel - vn * n;
  const float normal = vn < 0.0f ? -c.restitution * vn : vn;
  return v_wall + normal * n + (1.0f - c.friction) * tangential;
}

__host__ __device__ inline bool penetrates(float3 x, const DeviceBoundaries& b) {
  if (x.x < b.lo[0] || x.y < b.lo[1] || x.z < b.lo[2] || x.x > b.hi[0] || x.y > b.hi[1] || x.z > b.hi[2]) return true;
  for (int s = 0; s < b.solid_count; ++s) {
    if (bounding_gap(b.solids[s], x) > 0.0f) continue;
    if (sample(b.solids[s], x).distance < 0.0f) return true;
  }
  return false;
}

__host__ __device__ inline void set_component(float3& a, int axis, float value) {
  if (axis == 0) {
    a.x = value;
  } else if (axis == 1) {
    a.y = value;
  } else {
    a.z = value;
  }
}

// The CPU's slide_out_along_walls (src/sim/contacts.cpp): a particle a solid
// pins against the container's wall moves along the wall (the solid's normal
// less its components into the walls it touches) by the distance still to go,
// until it is out of the solid; the velocity then answers the solid and walls.
__host__ __device__ inline void slide_out_along_walls(float3& x, float3& v, const DeviceBoundaries& b, float skin,
                                             const DeviceParams& c) {
  int last = -1;
  float3 last_normal = make_float3(0.0f, 0.0f, 0.0f);
  for (int iteration = 0; iteration < 16; ++iteration) {
    int inside = -1;
    Sdf sdf{};
    for (int s = 0; s < b.solid_count; ++s) {
      if (bounding_gap(b.solids[s], x) >= skin) continue;
      const Sdf q = sample(b.solids[s], x);
      if (q.distance < skin) {
        inside = s;
        sdf = q;
        break;
      }
    }
    if (inside < 0) break;
    float3 along = sdf.normal;
    for (int a = 0; a < 3; ++a) {
      const float lo = b.lo[a] + skin, hi = b.hi[a] - skin, xa = component(x, a), na = component(along, a);
      if ((xa <= lo && na < 0.0f) || (xa >= hi && na > 0.0f)) set_component(along, a, 0.0f);
    }
    const float length = norm(along);
    if (length < 1e-2f) break;  // a corner with no way out along the walls
    x += ((skin - sdf.distance) / length) * along;
    for (int a = 0; a < 3; ++a) set_component(x, a, fminf(fmaxf(component(x, a), b.lo[a] + skin), b.hi[a] - skin));
    last = inside;
    last_normal = sdf.normal;
  }
  if (last < 0) return;
  v = respond(v, velocity_at(b.solids[last], x), last_normal, c);
  for (int a = 0; a < 3; ++a) {
    const float xa = component(x, a), va = component(v, a);
    if (xa <= b.lo[a] + skin && va < 0.0f) v = respond(v, make_float3(0.0f, 0.0f, 0.0f), unit(a, 1.0f), c);
    if (xa >= b.hi[a] - skin && va > 0.0f) v = respond(v, make_float3(0.0f, 0.0f, 0.0f), unit(a, -1.0f), c);
  }
}

// The projection; true when the particle touched a wall.
__host__ __device__ inline bool resolve_contact(float3& x, float3& v, const DeviceBoundaries& b, const DeviceParams& c) {
  const float skin = 1e-3f * c.spacing;
  bool touched = false;
  for (int pass = 0; pass < 2; ++pass) {
    // As on the CPU: the second pass leaves a particle the first put on the skin.
    const float touch = pass == 0 ? skin : 0.5f * skin;
    for (int s = 0; s < b.solid_count; ++s) {
      const DeviceSolid& solid = b.solids[s];
      if (bounding_gap(solid, x) >= touch) continue;
      const Sdf sdf = sample(solid, x);
      if (sdf.distance >= touch) continue;
      x += (skin - sdf.distance) * sdf.normal;
      v = respond(v, velocity_at(solid, x), sdf.normal, c);
      touched = true;
    }
    for (int a = 0; a < 3; ++a) {
      const float lo = b.lo[a] + skin, hi = b.hi[a] - skin;
      const float xa = component(x, a);
      if (xa < lo) {
        set_component(x, a, lo);
        v = respond(v, make_float3(0.0f, 0.0f, 0.0f), unit(a, 1.0f), c);
        touched = true;
      } else if (xa > hi) {
        set_component(x, a, hi);
        v = respond(v, make_float3(0.0f, 0.0f, 0.0f), unit(a, -1.0f), c);
        touched = true;
      }
    }
  }
  if (touched && penetrates(x, b)) slide_out_along_walls(x, v, b, skin, c);
  return touched;
}

}  // namespace arfluid::cuda::sim
