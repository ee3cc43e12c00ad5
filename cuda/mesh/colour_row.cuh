// One row of 8 nodes of a brick's colour field, gathered from the particle
// grid: what the GPU's gather computes (colour_field.cu, one thread per row,
// each warp's 32 rows reading the particles together, gather_row_as_warp,
// which adds the same terms in the same order) and, called on the host, what
// cuda_mesh_twins_test holds against the CPU's ColourFieldBuilder without a GPU. The twin of mesh::gather_brick
// (src/mesh/colour_field.cpp) restricted to row (j, k): the same particles in
// the same order, the same clamped poly6 terms.
#pragma once

#include "cuda/mesh/device_lattice.hpp"

namespace arfluid::cuda::mesh {

// sim::NeighbourGrid::cell_of, per axis: clamped into the grid.
__host__ __device__ inline int cell_along(float x, float origin, float inv_cell, int dims) {
  const float f = (x - origin) * inv_cell;
  return f >= 0.0f ? (f < static_cast<float>(dims) ? static_cast<int>(f) : dims - 1) : 0;
}

// acc[i] = c_s at node (i, j, k) of linear brick `brick`; scale = V · W_cs(0, h).
__host__ __device__ inline void gather_row(const ParticleGrid& g, float h, float scale, const BrickLattice& f, int brick,
                                           int j, int k, float acc[kBrick]) {
  const int bi = brick % f.dims[0], bj = (brick / f.dims[0]) % f.dims[1], bk = brick / (f.dims[0] * f.dims[1]);
  const float lo[3] = {f.origin[0] + f.cell * static_cast<float>(bi * kBrick),
                       f.origin[1] + f.cell * static_cast<float>(bj * kBrick),
                       f.origin[2] + f.cell * static_cast<float>(bk * kBrick)};
  const float span = f.cell * (kBrick - 1);
  int c0[3], c1[3];
  for (int a = 0; a < 3; ++a) {
    c0[a] = cell_along(lo[a] - h, g.origin[a], g.inv_cell, g.dims[a]);
    c1[a] = cell_along(lo[a] + span + h, g.origin[a], g.inv_cell, g.dims[a]);
  }
  const float inv_cell = 1.0f / f.cell;
  const float hr = h * inv_cell;
  const float hr2 = hr * hr;
  const float inv_hr2 = 1.0f / hr2;
#pragma unroll
  for (int i = 0; i < kBrick; ++i) acc[i] = 0.0f;
  for (int ck = c0[2]; ck <= c1[2]; ++ck) {
    for (int cj = c0[1]; cj <= c1[1]; ++cj) {
      const int row = g.dims[0] * (cj + g.dims[1] * ck);
      const uint32_t begin = g.cell_start[row + c0[0]], end = g.cell_start[row + c1[0] + 1];
      for (uint32_t s = begin; s < end; ++s) {
        const float4 q = g.sorted[s];  // on the GPU the same address across the block: one broadcast read
        const float px = (q.x - lo[0]) * inv_cell, py = (q.y - lo[1]) * inv_cell, pz = (q.z - lo[2]) * inv_cell;
        const int k0 = max(0, static_cast<int>(ceilf(pz - hr))), k1 = min(kBrick - 1, static_cast<int>(floorf(pz + hr)));
        const int j0 = max(0, static_cast<int>(ceilf(py - hr))), j1 = min(kBrick - 1, static_cast<int>(floorf(py + hr)));
        if (k < k0 || k > k1 || j < j0 || j > j1 || px + hr < 0.0f || px - hr > static_cast<float>(kBrick - 1)) continue;
        const float dz = static_cast<float>(k) - pz, dy = static_cast<float>(j) - py;
        const float r2yz = dy * dy + dz * dz;
        if (r2yz >= hr2) continue;
#pragma unroll
        for (int i = 0; i < kBrick; ++i) {
          const float dx = static_cast<float>(i) - px;
          const float w = fmaxf(0.0f, 1.0f - (r2yz + dx * dx) * inv_hr2);
          acc[i] += scale * w * w * w;
        }
      }
    }
  }
}

}  // namespace arfluid::cuda::mesh
