// Final projection of a substep: no particle ends inside a solid or outside
// the container.
//
// A particle closer to a wall than a small skin is moved onto the skin along
// the wall normal; its velocity relative to the wall is split into normal and
// tangential parts: an approaching normal part is reversed and scaled by the
// restitution, the tangential part scaled by (1 − friction). The wall's own
// velocity (rigid motion of a solid, zero for the container) is added back, so
// a moving solid pushes the liquid. Two passes settle particles caught between
// a solid and a container face; whatever is still inside is counted, not hidden.
#pragma once

#include <cstdint>
#include <limits>

#include "sim/clavet2005.hpp"

namespace arfluid::sim {

struct ContactStats {
  uint64_t contacts = 0;      // particles projected this substep
  uint64_t penetrations = 0;  // particles still inside a solid or outside the container after projection
  float max_speed = 0;        // after the cap and the contacts (m/s)
  uint32_t first_bad_id = std::numeric_limits<uint32_t>::max();  // lowest id with a non-finite position or velocity
};

// The end of a substep, one loop: Alg. 1 line 11, v ← (x − x_prev)/Δt capped at
// p.max_speed, then the contact projection, then the NaN check.
ContactStats RecomputeVelocitiesAndResolveContacts(FluidState& s, const SimParameters& p, const Boundaries& b, float dt);

// Particles now inside a solid (signed distance < 0) or outside the container.
uint64_t CountPenetrations(const FluidState& s, const Boundaries& b);

}  // namespace arfluid::sim
