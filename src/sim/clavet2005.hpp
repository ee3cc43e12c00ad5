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
#include "sim/thread_totals.hpp"
#include "sim/wall_weight.hpp"

namespace arfluid::sim {

struct Boundaries {
  Aabb container;
  std::span<const Solid> solids;
  const WallWeight* wall_weight = nullptr;
};

// Every function below is one pass over the particles written as an orphaned
// `omp for`: called inside a parallel region (Simulation keeps one per
// substep) the threads share its loop, and it returns after a barrier, so the
// next pass sees its results; called outside a region, one thread runs it.

// Neighbour lists: for every particle, the others within `radius` (grid built on
// s.x, particles sorted by its cells); records x_build = x, and the lists'
// overflow, added to `overflow` (a variable shared by the team). The lists are
// the same, index for index, whichever way they are built: four candidates at a
// time (any CPU) or sixteen (x86-64 with AVX-512F, chosen at run time; the
// environment variable ARFLUID_FOUR_LANES keeps the four, here and in the pair
// loops). `lanes` 0: the widest this CPU has; 4 or 16 to choose (16 where
// absent falls back to 4).
class NeighbourGrid;
void BuildNeighbourLists(FluidState& s, const NeighbourGrid& grid, float radius, uint64_t& overflow, int lanes = 0);
// The widest list build and pair loops this CPU runs: 16 (AVX-512F) or 4.
// Either gives the same bits (simd16.hpp); limit_lanes(4) keeps the four-lane
// code from then on (tests compare the two), limit_lanes(16) lifts it.
int widest_lanes();
void limit_lanes(int lanes);

// Alg. 1 lines 2-8 (one loop): gravity v += Δt g, the pairwise viscosity
// impulse of Alg. 5
//   I = Δt (1 − q)(σ u + β u²) r̂,  u = (v_i − v_j)·r̂ > 0 (approaching pairs only),
// applied half to each particle (v_i −= I/2), then x_prev ← x, x ← x + Δt v.
// Reads the neighbours (of the `lists` given) from packed_x and packed_v, writes
// packed_pred. Returns (to every thread) max |x − x_build|² of the predicted positions.
float ApplyViscosityAndPredict(FluidState& s, const SimParameters& p, float dt, ListKind lists, ThreadTotals& totals);

// Alg. 3-4: springs between neighbours, rest length L yielding by plasticity α
// beyond the yield ratio γ, displacement D = Δt² k_s (1 − L/h)(L − r) r̂, half to each.
// A spring breaks when L > h (the paper) or its ends part beyond h. Writes x and
// packed_pred; returns max |x − x_build|² as above.
float ApplyViscoelasticSprings(FluidState& s, const SimParameters& p, float dt, ThreadTotals& totals);

// Alg. 2, double density relaxation, with wall weights (seed eq. 6), at the
// positions of packed_pred (= x), in its two loops. First, over the Verlet lists:
//   ρ_i = Σ_j (1 − q)² + Z_wall(d_i),  ρ_near_i = Σ_j (1 − q)³ + Z_wall_near(d_i)
//   P_i = k (ρ_i − ρ0),  P_near_i = k_near ρ_near_i
// keeping the close lists (entries within h + close_margin) with their 1 − q.
// `lists`: the Verlet lists, or (a further relaxation pass whose particles have
// all moved less than close_margin/2 since the last density pass) the close
// lists, which are then rebuilt in place.
void ComputeDensities(FluidState& s, const SimParameters& p, const Boundaries& b, float close_margin,
                      ListKind lists = ListKind::verlet);
// Then, over the close lists:
//   Δx_i = −½ Δt² Σ_j [(P_i + P_j)(1 − q) + (P_near_i + P_near_j)(1 − q)²] r̂_ij
//          + Δt² Σ_walls [P_i G_wall(d) + P_near_i G_wall_near(d)] n_wall
void ApplyRelaxationDisplacements(FluidState& s, const SimParameters& p, const Boundaries& b, float dt);

// Before a further relaxation pass in the same substep: packed_pred ← x (the
// positions the last displacement pass moved in place). Returns (to every
// thread) max |x − x_build|² (drift2) and max |x − x_pred|² (moved2, from
// the last density pass's positions), which say the lists that still fit.
PassTotals RefreshPredicted(FluidState& s, ThreadTotals& totals);

}  // namespace arfluid::sim
