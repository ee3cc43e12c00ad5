// Final projection of a substep: no particle ends inside a solid or outside
// the container.
//
// A particle closer to a wall than a small skin is moved onto the skin along
// the wall normal; its velocity relative to the wall is split into normal and
// tangential parts: an approaching normal part is reversed and scaled by the
// restitution, the tangential part scaled by (1 − friction). The wall's own
// velocity (rigid motion of a solid, zero for the container) is added back, so
// a moving solid pushes the liquid. Two passes settle particles caught between
// a solid and a container face, and a particle a solid still pins against a
// wall slides along it out of the solid; whatever is still inside is counted,
// not hidden.
#pragma once

#include <cstdint>

#include "sim/clavet2005.hpp"

namespace arfluid::sim {

// The end of a substep, one loop: Alg. 1 line 11, v ← (x − x_prev)/Δt capped at
// p.max_speed, then the contact projection, then the NaN check; x and v are
// copied into packed_x and packed_v for the next substep. An orphaned `omp for`
// without a barrier at its end (clavet2005.hpp): each thread stores its counts,
// top speed, drift from x_build, distance from packed_pred (the positions of
// the density pass) and lowest non-finite id in `totals`, to be
// combined after the region (or a barrier).
void RecomputeVelocitiesAndResolveContacts(FluidState& s, const SimParameters& p, const Boundaries& b, float dt,
                                           ThreadTotals& totals);

// Particles now inside a solid (signed distance < 0) or outside the container.
uint64_t CountPenetrations(const FluidState& s, const Boundaries& b);

// The projection of one particle at x with velocity v, as the loop above does
// it (the CUDA kernel's twin test holds its own against this); true when it
// touched a wall. And whether x is inside a solid or outside the container.
bool ResolveContact(Eigen::Vector3f& x, Eigen::Vector3f& v, const SimParameters& p, const Boundaries& b);
bool Penetrates(const Eigen::Vector3f& x, const Boundaries& b);

}  // namespace arfluid::sim
