// The GPU surface's host-side layouts and its row gather, run on the host
// against the CPU mesher's (no GPU needed, so CI runs it): the same lattice
// origin and bricks, the same particle grid, and the same colour field on
// every node of every stored brick.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <vector_functions.h>

#include "cuda/mesh/float_key.cuh"
#include "cuda/mesh/lattice_layout.hpp"
#include "cuda/mesh/tests/colour_twin.hpp"
#include "mesh/colour_field.hpp"
#include "mesh/lattice_shapes.hpp"

using namespace arfluid::cuda::mesh;
using Eigen::Vector3f;

namespace {

constexpr float kS = 0.01f;

Box box_of(const std::vector<Vector3f>& x) {
  Box b{{x[0].x(), x[0].y(), x[0].z()}, {x[0].x(), x[0].y(), x[0].z()}, static_cast<uint32_t>(x.size())};
  for (const Vector3f& p : x) {
    for (int a = 0; a < 3; ++a) b.lo[a] = std::min(b.lo[a], p[a]), b.hi[a] = std::max(b.hi[a], p[a]);
  }
  return b;
}

// Two balls, one off the lattice, and a one-layer sheet: bricks full, empty and cut.
std::vector<Vector3f> liquid() {
  std::vector<Vector3f> x = arfluid::mesh::lattice_ball(Vector3f(0.0137f, -0.021f, 0.5f), 6 * kS, kS);
  const std::vector<Vector3f> ball = arfluid::mesh::lattice_ball(Vector3f(0.2f, 0.0f, 0.5f), 4 * kS, kS);
  const std::vector<Vector3f> sheet = arfluid::mesh::lattice_fill(
      Vector3f(0, 0.1f, 0.45f), Vector3f(0.2f, 0.2f, 0.45f), kS, [](const Vector3f&) { return true; });
  x.insert(x.end(), ball.begin(), ball.end());
  x.insert(x.end(), sheet.begin(), sheet.end());
  return x;
}

}  // namespace

TEST(CudaMeshTwins, LatticeAndGridAreLaidAsOnTheCpu) {
  const std::vector<Vector3f> x = liquid();
  const float h = 2 * kS, cell = 0.5f * kS;
  arfluid::mesh::ColourFieldBuilder cpu;
  arfluid::mesh::BrickField field;
  cpu.build(x, {h, kS * kS * kS, cell}, field);
  const Box box = box_of(x);
  const BrickLattice f = lay_lattice(box, cell, h);
  const ParticleGrid g = lay_grid(box, h);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(f.origin[a], field.origin()[a]) << "axis " << a;
    EXPECT_EQ(f.dims[a], field.brick_dims()[a]) << "axis " << a;
    EXPECT_EQ(g.dims[a], cpu.grid().dims[a]) << "axis " << a;
    EXPECT_EQ(g.origin[a], cpu.grid().origin[a]) << "axis " << a;
  }
  EXPECT_EQ(g.inv_cell, 1.0f / cpu.grid().cell_size);
  EXPECT_EQ(g.cells + 1, static_cast<int>(cpu.grid().cell_start.size()));
  // A box too wide: the CPU's refusal.
  const Box wide{{0, 0, 0}, {1000, 1000, 1000}, 2};
  EXPECT_THROW(lay_lattice(wide, cell, h), std::length_error);
}

TEST(CudaMeshTwins, RowGatherMatchesTheCpuColourFieldOnEveryStoredNode) {
  const std::vector<Vector3f> x = liquid();
  const float h = 2 * kS, cell = 0.5f * kS, scale = kS * kS * kS * arfluid::mesh::colour_kernel(0.0f, h);
  arfluid::mesh::ColourFieldBuilder cpu;
  arfluid::mesh::BrickField field;
  cpu.build(x, {h, kS * kS * kS, cell}, field);
  const arfluid::sim::NeighbourGrid& grid = cpu.grid();
  std::vector<float4> sorted;
  for (const uint32_t id : grid.sorted_ids) sorted.push_back(make_float4(x[id].x(), x[id].y(), x[id].z(), 0.0f));
  const Box box = box_of(x);
  BrickLattice f = lay_lattice(box, cell, h);
  ParticleGrid g = lay_grid(box, h);
  g.cell_start = grid.cell_start.data();
  g.sorted = sorted.data();

  float worst = 0, largest = 0;
  long nodes = 0;
  for (int slot = 0; slot < field.active_count(); ++slot) {
    const Eigen::Vector3i b = field.brick_of_slot(slot);
    const int brick = b.x() + f.dims[0] * (b.y() + f.dims[1] * b.z());
    for (int k = 0; k < kBrick; ++k) {
      for (int j = 0; j < kBrick; ++j) {
        float row[kBrick];
        twins::colour_row(g, h, scale, f, brick, j, k, row);
        const float* want = field.values(slot) + arfluid::mesh::BrickField::local_index(0, j, k);
        for (int i = 0; i < kBrick; ++i) {
          worst = std::max(worst, std::abs(row[i] - want[i]));
          largest = std::max(largest, want[i]);
          ++nodes;
        }
      }
    }
  }
  std::printf("row gather vs CPU colour field: %ld nodes of %d bricks, largest value %.3f, largest difference %.3g\n",
              nodes, field.active_count(), largest, worst);
  EXPECT_GT(largest, 0.9f) << "the liquid's interior should reach c ~ 1";
  EXPECT_GT(nodes, 50000);
  EXPECT_LT(worst, 1e-5f);
}

// The keys the mesh's box is reduced with on the device (float_key.cuh): the
// floats' order, and back to the same float.
TEST(CudaMeshTwins, FloatKeysKeepTheOrderAndRoundTrip) {
  const std::vector<float> sorted = {-FLT_MAX, -1e30f, -2.5f, -1.0f, -FLT_MIN, -1e-45f, -0.0f, 0.0f,
                                     1e-45f,   FLT_MIN, 1.0f,  1.5f,  3e20f,    FLT_MAX};
  for (size_t i = 0; i < sorted.size(); ++i) {
    const uint32_t key = float_key(sorted[i]);
    EXPECT_EQ(std::signbit(key_float(key)), std::signbit(sorted[i])) << sorted[i];
    EXPECT_EQ(key_float(key), sorted[i]);
    if (i > 0) {
      EXPECT_LT(float_key(sorted[i - 1]), key) << sorted[i - 1] << " < " << sorted[i];
    }
    EXPECT_NE(key, 0u);                // 0 is below every key: the tail's start
    EXPECT_NE(~key, 0u) << sorted[i];  // and below every inverted key
  }
}
