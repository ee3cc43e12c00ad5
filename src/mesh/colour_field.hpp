// The colour field of Fujisawa & Kato 2009, eq. 7, on a sparse node lattice.
//
//   c_s(x) = sum_j V W_cs(x_j - x, h),   W_cs(r, h) = 315 / (64 pi h^9) (h^2 - |r|^2)^3  for |r| < h
//
// W_cs is the poly6 kernel of Mueller et al. 2003: smooth (C^1 at r = h, its
// gradient vanishes there), compact, and normalised, so with V = s^3 (the
// volume each particle of spacing s stands for) c_s is ~1 inside the liquid
// and 0 farther than h from every particle. The surface is c_s = T with
// T = 0.5 by default: on a flat liquid face that is exactly where the liquid's
// continuum boundary lies (half of the kernel's mass is inside), i.e. half a
// spacing beyond the last particle layer. See src/mesh/README.md.
//
// Evaluation is a gather per brick: each 8^3-node brick collects the particles
// of the neighbour-grid cells within h of it, so bricks are independent (no
// atomics, no races) and run in parallel. Only bricks within h of a particle
// are stored; cost grows with the particle count, not the box volume.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "mesh/brick_field.hpp"
#include "sim/neighbour_grid.hpp"

namespace arfluid::mesh {

// W_cs(r, h) of eq. 7 (poly6), in 1/m^3.
inline float colour_kernel(float r2, float h) noexcept {
  const float h2 = h * h;
  if (r2 >= h2) return 0.0f;
  const float d = h2 - r2;
  return 315.0f / (64.0f * 3.14159265358979f * h2 * h2 * h2 * h2 * h) * d * d * d;
}

struct ColourFieldParams {
  float kernel_radius = 0;    // h (m)
  float particle_volume = 0;  // V = s^3 (m^3)
  float cell_size = 0;        // node spacing of the lattice (m)
};

class ColourFieldBuilder {
 public:
  // Lays the lattice over the particles' bounding box plus a margin of h and
  // one cell (nodes aligned to multiples of cell_size, so the lattice does not
  // swim with the box), and evaluates c_s on every node within h of a
  // particle. Positions must be finite. Reuses its buffers between calls.
  void build(std::span<const Eigen::Vector3f> positions, const ColourFieldParams& params, BrickField& field);

  // The sorted particle grid of the last build (cell size >= h).
  const sim::NeighbourGrid& grid() const noexcept { return grid_; }

 private:
  sim::NeighbourGrid grid_;
  std::vector<Eigen::Vector3f> sorted_;  // positions in grid order, for contiguous reads
};

}  // namespace arfluid::mesh
