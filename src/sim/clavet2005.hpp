// Clavet, Beaudoin, Poulin 2005, "Particle-based viscoelastic fluid
// simulation" — the prediction-relaxation steps (seed eq. 2-5), in gather form.
//
// Each function is one loop over particles in which particle i reads a
// read-only snapshot (positions, velocities, pressures) and writes only its own
// result, summing symmetric pair terms. Unlike the paper's in-place
// (Gauss-Seidel) loops this has no races, gives the same result for any thread
// count, and is what the CUDA kernels compute one thread per particle.
// Boundaries (container faces and SDF solids) enter through the Harada 2007
// wall weights (wall_weight.hpp).
#pragma once

#include <span>

#include "sim/fluid_state.hpp"
#include "sim/parameters.hpp"
#include "sim/scene.hpp"
#include "sim/solid.hpp"
#include "sim/wall_weight.hpp"

namespace arfluid::sim {

struct Boundaries {
  Aabb container;
  std::span<const Solid> solids;
  const WallWeight* wall_weight = nullptr;
};

// Neighbour lists: for every particle, the others within `radius` (grid built on s.x).
class NeighbourGrid;
void BuildNeighbourLists(FluidState& s, const NeighbourGrid& grid, float radius, uint64_t& overflow);

// Alg. 1 lines 2-8 (one loop): gravity v += Δt g, the pairwise viscosity
// impulse of Alg. 5
//   I = Δt (1 − q)(σ u + β u²) r̂,  u = (v_i − v_j)·r̂ > 0 (approaching pairs only),
// applied half to each particle (v_i −= I/2), then x_prev ← x, x ← x + Δt v.
void ApplyViscosityAndPredict(FluidState& s, const SimParameters& p, float dt);

// Alg. 3-4: springs between neighbours, rest length L yielding by plasticity α
// beyond the yield ratio γ, displacement D = Δt² k_s (1 − L/h)(L − r) r̂, half to each.
// A spring breaks when L > h (the paper) or its ends part beyond h.
void ApplyViscoelasticSprings(FluidState& s, const SimParameters& p, float dt);

// Alg. 2, double density relaxation, with wall weights (seed eq. 6):
//   ρ_i = Σ_j (1 − q)² + Z_wall(d_i),  ρ_near_i = Σ_j (1 − q)³ + Z_wall_near(d_i)
//   P_i = k (ρ_i − ρ0),  P_near_i = k_near ρ_near_i
//   Δx_i = −½ Δt² Σ_j [(P_i + P_j)(1 − q) + (P_near_i + P_near_j)(1 − q)²] r̂_ij
//          + Δt² Σ_walls [P_i G_wall(d) + P_near_i G_wall_near(d)] n_wall
void DoubleDensityRelaxation(FluidState& s, const SimParameters& p, const Boundaries& b, float dt);

}  // namespace arfluid::sim
