// Colour field gather on the sparse lattice (see colour_field.hpp).
#include "mesh/colour_field.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace arfluid::mesh {

namespace {

// Wider vectors where the CPU has them (AVX2+FMA: one 8-node row per instruction).
// Not under ThreadSanitizer: the clones' ifunc resolver runs while the program
// is loaded, before TSan's runtime is up, and crashes there.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(ARFLUID_TSAN)
#define ARFLUID_MESH_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define ARFLUID_MESH_CLONES
#endif

// Adds the contribution of every particle of `grid` near brick `slot` to its nodes.
ARFLUID_MESH_CLONES void gather_brick(const sim::NeighbourGrid& grid, std::span<const Eigen::Vector3f> sorted, float h, float scale,
                  BrickField& field, int slot) noexcept {
  const float cell = field.cell_size();
  const Eigen::Vector3f brick_lo = field.origin() + cell * (field.brick_of_slot(slot) * kB).cast<float>();
  const Eigen::Vector3f reach = Eigen::Vector3f::Constant(h);
  const Eigen::Vector3i c0 = grid.cell_of(brick_lo - reach);
  const Eigen::Vector3i c1 = grid.cell_of(brick_lo + Eigen::Vector3f::Constant(cell * (kB - 1)) + reach);
  // Everything below in node units of this brick: node (i,j,k) is at (i,j,k).
  const float inv_cell = 1.0f / cell;
  const float hr = h * inv_cell;
  const float hr2 = hr * hr;
  const float inv_hr2 = 1.0f / hr2;
  float* values = field.values(slot);

  for (int ck = c0.z(); ck <= c1.z(); ++ck) {
    for (int cj = c0.y(); cj <= c1.y(); ++cj) {
      const uint32_t row = grid.linear(0, cj, ck);
      const uint32_t begin = grid.cell_start[row + c0.x()];
      const uint32_t end = grid.cell_start[row + c1.x() + 1];
      for (uint32_t s = begin; s < end; ++s) {
        const Eigen::Vector3f p = (sorted[s] - brick_lo) * inv_cell;
        const int k0 = std::max(0, static_cast<int>(std::ceil(p.z() - hr)));
        const int k1 = std::min(kB - 1, static_cast<int>(std::floor(p.z() + hr)));
        const int j0 = std::max(0, static_cast<int>(std::ceil(p.y() - hr)));
        const int j1 = std::min(kB - 1, static_cast<int>(std::floor(p.y() + hr)));
        if (k0 > k1 || j0 > j1 || p.x() + hr < 0.0f || p.x() - hr > static_cast<float>(kB - 1)) continue;
        float dx2[kB];
        for (int i = 0; i < kB; ++i) dx2[i] = (static_cast<float>(i) - p.x()) * (static_cast<float>(i) - p.x());
        for (int k = k0; k <= k1; ++k) {
          const float dz = static_cast<float>(k) - p.z();
          for (int j = j0; j <= j1; ++j) {
            const float dy = static_cast<float>(j) - p.y();
            const float r2yz = dy * dy + dz * dz;
            if (r2yz >= hr2) continue;
            // A full row of 8 nodes, clamped rather than branched, so it vectorises.
            float* out = values + BrickField::local_index(0, j, k);
            for (int i = 0; i < kB; ++i) {
              const float q = std::max(0.0f, 1.0f - (r2yz + dx2[i]) * inv_hr2);
              out[i] += scale * q * q * q;
            }
          }
        }
      }
    }
  }
  field.update_range(slot);
}

}  // namespace

void ColourFieldBuilder::build(std::span<const Eigen::Vector3f> positions, const ColourFieldParams& params,
                               BrickField& field) {
  const float h = params.kernel_radius;
  const float cell = params.cell_size;
  if (!(h > 0.0f) || !(cell > 0.0f) || !(params.particle_volume > 0.0f)) {
    throw std::invalid_argument("ColourFieldBuilder: kernel radius, cell size and particle volume must be > 0");
  }
  if (positions.empty()) {
    field.reset(Eigen::Vector3f::Zero(), cell, Eigen::Vector3i::Zero());
    field.allocate();
    return;
  }
  Eigen::Vector3f lo = positions[0], hi = positions[0];
  for (const Eigen::Vector3f& p : positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }

  // Lattice: nodes at multiples of `cell`, covering [lo - h - cell, hi + h + cell].
  const float margin = h + cell;
  Eigen::Vector3f origin;
  Eigen::Vector3i brick_dims;
  for (int a = 0; a < 3; ++a) {
    const double first = std::floor((static_cast<double>(lo[a]) - margin) / cell);
    const double last = std::ceil((static_cast<double>(hi[a]) + margin) / cell);
    origin[a] = static_cast<float>(first * cell);
    const double nodes = last - first + 1;
    brick_dims[a] = static_cast<int>(std::min(1e9, std::ceil(nodes / kB)));
  }
  field.reset(origin, cell, brick_dims);

  grid_.build(positions, h, lo, hi);
  sorted_.resize(positions.size());
  for (size_t s = 0; s < positions.size(); ++s) sorted_[s] = positions[grid_.sorted_ids[s]];

  // Activate the bricks within h of the particles of each non-empty grid cell.
  const size_t cells = grid_.cell_start.size() - 1;
  for (size_t c = 0; c < cells; ++c) {
    const uint32_t begin = grid_.cell_start[c], end = grid_.cell_start[c + 1];
    if (begin == end) continue;
    Eigen::Vector3f clo = sorted_[begin], chi = sorted_[begin];
    for (uint32_t s = begin + 1; s < end; ++s) {
      clo = clo.cwiseMin(sorted_[s]);
      chi = chi.cwiseMax(sorted_[s]);
    }
    field.activate_box(clo.array() - h, chi.array() + h);
  }
  field.allocate();

  const float scale = params.particle_volume * colour_kernel(0.0f, h);  // V * 315/(64 pi h^3)
  const int n = field.active_count();
#pragma omp parallel for schedule(dynamic, 4)
  for (int slot = 0; slot < n; ++slot) gather_brick(grid_, sorted_, h, scale, field, slot);
}

}  // namespace arfluid::mesh
