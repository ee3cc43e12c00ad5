// The GPU surface's lattice and grid layouts (see lattice_layout.hpp).
#include "cuda/mesh/lattice_layout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "mesh/brick_field.hpp"
#include "sim/neighbour_grid.hpp"

namespace arfluid::cuda::mesh {

BrickLattice lay_lattice(const Box& box, float cell, float h) {
  BrickLattice f;
  f.cell = cell;
  const float margin = h + cell;
  int64_t bricks = 1;
  for (int a = 0; a < 3; ++a) {
    const double first = std::floor((static_cast<double>(box.lo[a]) - margin) / cell);
    const double last = std::ceil((static_cast<double>(box.hi[a]) + margin) / cell);
    f.origin[a] = static_cast<float>(first * cell);
    f.dims[a] = static_cast<int>(std::min(1e9, std::ceil((last - first + 1) / arfluid::mesh::BrickField::kBrick)));
    bricks *= f.dims[a];
  }
  if (bricks > arfluid::mesh::BrickField::kMaxBricks) {
    // The CPU's refusal, word for word (reset throws before it allocates anything).
    arfluid::mesh::BrickField().reset(Eigen::Vector3f(f.origin[0], f.origin[1], f.origin[2]), cell,
                                      Eigen::Vector3i(f.dims[0], f.dims[1], f.dims[2]));
  }
  f.bricks = static_cast<int>(bricks);
  return f;
}

ParticleGrid lay_grid(const Box& box, float h) {
  ParticleGrid g;
  float cell = h;
  for (;;) {
    int64_t cells = 1;
    for (int a = 0; a < 3; ++a) {
      g.dims[a] = std::max(1, static_cast<int>(std::ceil((box.hi[a] - box.lo[a]) / cell)));
      cells *= g.dims[a];
    }
    if (cells <= arfluid::sim::NeighbourGrid::kMaxCells) break;
    cell *= 1.25f;
  }
  for (int a = 0; a < 3; ++a) g.origin[a] = box.lo[a];
  g.inv_cell = 1.0f / cell;
  g.cells = g.dims[0] * g.dims[1] * g.dims[2];
  return g;
}

}  // namespace arfluid::cuda::mesh
