// Uniform grid of cubic cells for fixed-radius neighbour search.
//
// Particles are binned by a counting sort into `sorted_ids`, cell by cell, with
// `cell_start` the prefix sums of the cell counts. Within a cell, ids keep their
// input order, so the layout (and every loop over it) is deterministic. The same
// three flat arrays are what a GPU build of the grid produces, so a CUDA kernel
// can read a CPU-built grid and vice versa. Rebuilding with the same sizes
// allocates nothing.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace arfluid::sim {

struct NeighbourGrid {
  // A grid never holds more cells than this; past it the cells are enlarged
  // (queries stay exact: `for_each_near` visits as many cells as the radius needs).
  static constexpr int64_t kMaxCells = int64_t{1} << 24;

  float cell_size = 0;
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();  // min corner of cell (0,0,0)
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();    // cells per axis
  std::vector<uint32_t> cell_start;     // dims.prod()+1 prefix sums: cell c holds sorted_ids[cell_start[c]..cell_start[c+1])
  std::vector<uint32_t> sorted_ids;     // particle indices ordered by cell
  std::vector<uint32_t> particle_cell;  // linear cell of each particle

  // Bins positions into cells over [lo, hi] (points outside are clamped into the border cells).
  void build(std::span<const Eigen::Vector3f> positions, float cell_size, const Eigen::Vector3f& lo,
             const Eigen::Vector3f& hi);

  // The cell holding p, clamped into the grid (NaN coordinates go to cell 0).
  Eigen::Vector3i cell_of(const Eigen::Vector3f& p) const noexcept {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a) {
      const float f = (p[a] - origin[a]) * inv_cell_size_;
      c[a] = f >= 0.0f ? (f < static_cast<float>(dims[a]) ? static_cast<int>(f) : dims[a] - 1) : 0;
    }
    return c;
  }

  uint32_t linear(int i, int j, int k) const noexcept {
    return static_cast<uint32_t>(i + dims.x() * (j + dims.y() * k));
  }

  // Calls f(uint32_t particle) for every particle in the 27 (or more, if
  // radius > cell_size) cells overlapping the cube of half-size `radius` around p.
  // Order: cells by increasing k, j, i; within a cell, increasing particle index.
  template <class F>
  void for_each_near(const Eigen::Vector3f& p, float radius, F&& f) const {
    const Eigen::Vector3f r = Eigen::Vector3f::Constant(radius);
    const Eigen::Vector3i lo = cell_of(p - r);
    const Eigen::Vector3i hi = cell_of(p + r);
    for (int k = lo.z(); k <= hi.z(); ++k) {
      for (int j = lo.y(); j <= hi.y(); ++j) {
        // Cells i = lo.x..hi.x of one row are contiguous in sorted_ids.
        const uint32_t row = linear(0, j, k);
        const uint32_t begin = cell_start[row + lo.x()];
        const uint32_t end = cell_start[row + hi.x() + 1];
        for (uint32_t s = begin; s < end; ++s) f(sorted_ids[s]);
      }
    }
  }

 private:
  float inv_cell_size_ = 0;
};

}  // namespace arfluid::sim
