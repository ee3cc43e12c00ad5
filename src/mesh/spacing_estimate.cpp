// Median nearest-neighbour distance (see spacing_estimate.hpp).
#include "mesh/spacing_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "sim/neighbour_grid.hpp"

namespace arfluid::mesh {

float estimate_particle_spacing(std::span<const Eigen::Vector3f> positions) {
  if (positions.size() < 2) throw std::invalid_argument("cannot estimate the particle spacing from fewer than two particles");
  Eigen::Vector3f lo = positions[0], hi = positions[0];
  for (const Eigen::Vector3f& p : positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // First guess of the spacing from the extent per particle, over the axes
  // the particles actually spread along (a flat sheet is two-dimensional).
  const Eigen::Vector3f extent = hi - lo;
  double measure = 1;
  int dim = 0;
  for (int a = 0; a < 3; ++a) {
    if (extent[a] > 1e-3f * extent.maxCoeff()) {
      measure *= extent[a];
      ++dim;
    }
  }
  if (dim == 0) throw std::invalid_argument("cannot estimate the particle spacing: all particles are at one point");
  const float guess = static_cast<float>(std::pow(measure / static_cast<double>(positions.size()), 1.0 / dim));

  sim::NeighbourGrid grid;
  grid.build(positions, std::max(guess, 1e-6f * extent.maxCoeff()), lo, hi);

  // A strided sample keeps this O(sample) on large sets; the median is robust to it.
  const size_t stride = std::max<size_t>(1, positions.size() / 4096);
  std::vector<float> nearest;
  for (size_t i = 0; i < positions.size(); i += stride) {
    const Eigen::Vector3f& p = positions[i];
    float best2 = std::numeric_limits<float>::infinity();
    // Grow the search cube until the nearest one found lies inside it (then it is the nearest).
    for (float r = grid.cell_size; r <= 2.0f * extent.maxCoeff() + grid.cell_size; r *= 2.0f) {
      grid.for_each_near(p, r, [&](uint32_t j) {
        const float d2 = (positions[j] - p).squaredNorm();
        if (d2 > 0.0f && d2 < best2) best2 = d2;
      });
      if (best2 <= r * r) break;
    }
    if (std::isfinite(best2)) nearest.push_back(std::sqrt(best2));
  }
  if (nearest.empty()) throw std::invalid_argument("cannot estimate the particle spacing: all particles coincide");
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  return nearest[nearest.size() / 2];
}

}  // namespace arfluid::mesh
