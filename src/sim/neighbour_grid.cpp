// Counting-sort build of the uniform neighbour grid (see neighbour_grid.hpp).
#include "sim/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace arfluid::sim {

void NeighbourGrid::build(std::span<const Eigen::Vector3f> positions, float cell_size_in, const Eigen::Vector3f& lo,
                          const Eigen::Vector3f& hi) {
  if (!(cell_size_in > 0.0f) || !lo.allFinite() || !hi.allFinite() || (hi.array() < lo.array()).any()) {
    throw std::invalid_argument("NeighbourGrid::build: needs cell_size > 0 and finite lo <= hi");
  }
  cell_size = cell_size_in;
  const Eigen::Vector3f extent = hi - lo;
  for (;;) {
    for (int a = 0; a < 3; ++a) dims[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell_size)));
    if (int64_t{dims.x()} * dims.y() * dims.z() <= kMaxCells) break;
    cell_size *= 1.25f;
  }
  origin = lo;
  inv_cell_size_ = 1.0f / cell_size;

  const size_t n = positions.size();
  const size_t cells = static_cast<size_t>(dims.prod());
  cell_start.assign(cells + 1, 0);
  particle_cell.resize(n);
  sorted_ids.resize(n);

  // Counting sort: count per cell (shifted by one), prefix-sum, then scatter in
  // particle order so each cell lists its particles by increasing index.
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i c = cell_of(positions[i]);
    const uint32_t cell = linear(c.x(), c.y(), c.z());
    particle_cell[i] = cell;
    ++cell_start[cell + 1];
  }
  for (size_t c = 0; c < cells; ++c) cell_start[c + 1] += cell_start[c];
  for (size_t i = 0; i < n; ++i) {
    // cell_start[c] serves as the write cursor of cell c, then is restored below.
    sorted_ids[cell_start[particle_cell[i]]++] = static_cast<uint32_t>(i);
  }
  for (size_t c = cells; c > 0; --c) cell_start[c] = cell_start[c - 1];
  cell_start[0] = 0;
}

}  // namespace arfluid::sim
