// One particle's end of a substep (contacts.hpp), for the contacts kernel and
// for the last relaxation pass that runs it in the same thread
// (relaxation_and_contacts, clavet2005.hpp): v = (x_relaxed − x)/Δt capped
// at max_speed, the contact projection, x, v and id written as the next
// substep's (x and id into p.x_next and p.id_next, neighbour_grid.hpp), the
// particle's marks if it moved far from its list (close_lists.cuh), and what
// the totals take from it.
#pragma once

#include <cstdint>

#include "cuda/sim/close_lists.cuh"
#include "cuda/sim/contact_projection.cuh"
#include "cuda/sim/totals.cuh"

namespace arfluid::cuda::sim {

// What one particle adds to the substep's totals (the neutral values for a thread past the last particle).
struct ContactTally {
  uint32_t touched = 0, inside = 0, bad_id = 0xffffffffu;
  float speed2 = 0.0f, drift2 = 0.0f;  // |v|², |x − x_list|²
};

__device__ inline bool finite3(float3 a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }

// Particle i, relaxed to x; its marks carry `stamp`.
__device__ inline ContactTally velocity_and_contact(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                                                    const DeviceBoundaries& b, float dt, const DeviceTotals* totals,
                                                    int i, float3 x, uint32_t stamp) {
  ContactTally t;
  // x and id in their order before the substep's sort (DeviceParticles::from;
  // without a sort since the last velocities pass, sorted, written in place).
  const uint32_t before = p.from != nullptr ? p.from[i] : static_cast<uint32_t>(i);
  float4* const x_out = p.x_next != nullptr ? p.x_next : p.x;
  uint32_t* const id_out = p.id_next != nullptr ? p.id_next : p.id;
  float3 v = (1.0f / dt) * (x - xyz(p.x[before]));
  const float v2 = dot(v, v);
  if (v2 > c.max_speed * c.max_speed) v = (c.max_speed / sqrtf(v2)) * v;
  t.touched = resolve_contact(x, v, b, c) ? 1 : 0;
  t.inside = penetrates(x, b) ? 1 : 0;
  t.speed2 = dot(v, v);
  const uint32_t id = p.id[before];
  if (!finite3(x) || !finite3(v)) t.bad_id = id;
  x_out[i] = record(x);
  id_out[i] = id;
  p.v[i] = record(v);
  const float3 off_list = x - xyz(p.x_list[i]);
  t.drift2 = dot(off_list, off_list);
  // The next substep's viscosity reads the lists at x (close_lists.cuh, movers).
  mark_if_mover(g, c, totals, t.drift2, x, stamp);
  return t;
}

// The warp's tallies into the totals, the largest drift into *drift2_bits
// (every lane of the warp calls it, totals.cuh).
__device__ inline void add_contact_tally(DeviceTotals* totals, const ContactTally& t, uint32_t* drift2_bits) {
  add_count(&totals->contacts, t.touched);
  add_count(&totals->penetrations, t.inside);
  max_float(&totals->speed2_bits, t.speed2);
  max_float(drift2_bits, t.drift2);
  min_id(&totals->first_bad_id, t.bad_id);
}

}  // namespace arfluid::cuda::sim
