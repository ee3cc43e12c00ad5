// The GPU twins of the CPU's formulas, called on the host (no GPU needed, so
// this runs in CI too): signed distances, normals and rigid velocities of
// every solid type at random poses, the Harada wall-weight and edge tables,
// and the grid's cell index, against sim::Solid, sim::WallWeight and
// sim::NeighbourGrid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "cuda/sim/cuda_backend.hpp"
#include "cuda/sim/tests/device_twins.hpp"
#include "sim/contacts.hpp"
#include "sim/neighbour_grid.hpp"
#include "sim/solid.hpp"
#include "sim/wall_weight.hpp"

using namespace arfluid;
using Eigen::Vector3f;

namespace {

std::vector<float4> as_float4(const std::vector<sim::WallSample>& table) {
  std::vector<float4> out;
  for (const sim::WallSample& s : table) out.push_back(float4{s.density, s.near_density, s.push, s.near_push});
  return out;
}

}  // namespace

TEST(CudaTwins, SolidsMatchTheCpu) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int checked = 0, inside = 0;
  for (const sim::SolidType type : {sim::SolidType::sphere, sim::SolidType::box, sim::SolidType::capsule}) {
    for (int pose = 0; pose < 20; ++pose) {
      sim::Solid s;
      s.type = type;
      s.radius = 0.03f;
      s.half_extents = Vector3f(0.04f, 0.02f, 0.03f);
      s.half_length = 0.05f;
      s.R_world_solid = Eigen::Quaternionf(Eigen::Vector4f(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
      s.t_world_solid = 0.1f * Vector3f(u(rng), u(rng), u(rng));
      s.linear_velocity = Vector3f(u(rng), u(rng), u(rng));
      s.angular_velocity = 5.0f * Vector3f(u(rng), u(rng), u(rng));
      const cuda::sim::DeviceSolid d = cuda::sim::device_solid(s);
      EXPECT_FLOAT_EQ(d.bounding_radius, s.bounding_radius());
      for (int k = 0; k < 200; ++k) {
        const Vector3f x = s.t_world_solid + 0.06f * Vector3f(u(rng), u(rng), u(rng));
        const sim::SdfSample cpu = s.sample(x);
        const Vector3f v_cpu = s.velocity_at(x);
        const cuda::sim::twins::SdfResult gpu = cuda::sim::twins::sample_solid(d, x.x(), x.y(), x.z());
        ASSERT_NEAR(gpu.distance, cpu.distance, 1e-6f) << "type " << int(type) << " at " << x.transpose();
        for (int a = 0; a < 3; ++a) {
          ASSERT_NEAR(gpu.normal[a], cpu.normal[a], 1e-5f) << "type " << int(type) << " axis " << a;
          ASSERT_NEAR(gpu.velocity[a], v_cpu[a], 1e-5f) << "type " << int(type) << " axis " << a;
        }
        inside += cpu.distance < 0;
        ++checked;
      }
    }
  }
  EXPECT_GT(inside, checked / 20) << "too few points inside the solids to test both branches";
}

TEST(CudaTwins, WallWeightTablesMatchTheCpu) {
  const float s = 0.01f, h = 0.02f;
  const sim::WallWeight ww(s, h);
  const std::vector<float4> table = as_float4(ww.table()), edge = as_float4(ww.edge_table());
  cuda::sim::DeviceBoundaries b;
  b.wall_table = table.data();
  b.wall_samples = static_cast<int>(table.size());
  b.edge_table = edge.data();
  b.edge_samples = sim::WallWeight::kEdgeSamples;
  for (int k = -5; k <= 260; ++k) {
    const float d = h * static_cast<float>(k) / 250.0f;
    const sim::WallSample cpu = ww.at(d);
    const float4 gpu = cuda::sim::twins::wall_sums(b, h, d);
    ASSERT_NEAR(gpu.x, cpu.density, 1e-6f) << "d = " << d;
    ASSERT_NEAR(gpu.y, cpu.near_density, 1e-6f) << "d = " << d;
    ASSERT_NEAR(gpu.z, cpu.push, 1e-6f) << "d = " << d;
    ASSERT_NEAR(gpu.w, cpu.near_push, 1e-6f) << "d = " << d;
    for (int m = -2; m <= 52; m += 3) {
      const float e = h * static_cast<float>(m) / 50.0f;
      const sim::WallSample ce = ww.edge(d, e);
      const float4 ge = cuda::sim::twins::edge_sums(b, h, d, e);
      ASSERT_NEAR(ge.x, ce.density, 1e-5f) << d << ", " << e;
      ASSERT_NEAR(ge.z, ce.push, 1e-5f) << d << ", " << e;
      ASSERT_NEAR(ge.w, ce.near_push, 1e-5f) << d << ", " << e;
    }
  }
  EXPECT_GT(ww.at(0.0f).density, 0.1f) << "the table should not be empty";
}

TEST(CudaTwins, CellIndexMatchesTheCpuGrid) {
  const Vector3f lo(-0.02f, -0.02f, -0.02f), hi(0.32f, 0.12f, 0.22f);
  std::vector<Vector3f> none;
  sim::NeighbourGrid cpu;
  cpu.build(none, 0.02f, lo, hi);
  cuda::sim::DeviceGrid gpu{};
  for (int a = 0; a < 3; ++a) {
    gpu.origin[a] = cpu.origin[a];
    gpu.dims[a] = cpu.dims[a];
  }
  gpu.inv_cell_size = gpu.inv_cell_x = 1.0f / cpu.cell_size;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.1f, 0.4f);  // some outside: clamped into the border cells
  for (int k = 0; k < 20000; ++k) {
    const Vector3f p(u(rng), u(rng), u(rng));
    const Eigen::Vector3i c = cpu.cell_of(p);
    ASSERT_EQ(cuda::sim::twins::cell_index(gpu, p.x(), p.y(), p.z()), cpu.linear(c.x(), c.y(), c.z())) << p.transpose();
  }
  const Vector3f nan = Vector3f::Constant(std::nanf(""));
  EXPECT_EQ(cuda::sim::twins::cell_index(gpu, nan.x(), nan.y(), nan.z()), 0u);
}

// The grid search skips the cells beyond reach of the point (the cube's
// corners) but no particle within reach: points sorted by cell as the GPU
// sorts them, queried at random points and reaches (some outside the grid,
// clamped into its border cells), against every pair by brute force; the
// visited indices increase (the order the sums and the close lists rely on).
// For cubic cells and for cells split in two along x (CudaOptions::x_splits).
TEST(CudaTwins, GridSearchVisitsEveryPointWithinReachInIncreasingOrder) {
  for (int splits : {1, 2}) {
    cuda::sim::DeviceGrid g{};
    const float cell = 0.01f;
    const float side[3] = {cell / static_cast<float>(splits), cell, cell};
    const int dims[3] = {14 * splits, 9, 11};
    for (int a = 0; a < 3; ++a) g.origin[a] = -0.02f, g.dims[a] = dims[a];
    g.inv_cell_size = 1.0f / cell;
    g.inv_cell_x = 1.0f / side[0];
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-0.05f, 0.16f);
    std::vector<Vector3f> points(6000);
    for (Vector3f& p : points) p = Vector3f(u(rng), u(rng), u(rng));
    auto key = [&](const Vector3f& p) { return cuda::sim::twins::cell_index(g, p.x(), p.y(), p.z()); };
    std::stable_sort(points.begin(), points.end(), [&](const Vector3f& a, const Vector3f& b) { return key(a) < key(b); });
    const int cells = dims[0] * dims[1] * dims[2];
    std::vector<uint32_t> start(static_cast<size_t>(cells) + 1);
    for (int c = 0, i = 0; c <= cells; ++c) {
      while (i < static_cast<int>(points.size()) && static_cast<int>(key(points[static_cast<size_t>(i)])) < c) ++i;
      start[static_cast<size_t>(c)] = static_cast<uint32_t>(i);
    }
    g.cell_start = start.data();
    size_t visited = 0, cube = 0;
    for (int q = 0; q < 400; ++q) {
      const Vector3f p(u(rng), u(rng), u(rng));
      const float reach = std::uniform_real_distribution<float>(0.5f * cell, 2.6f * cell)(rng);
      const std::vector<uint32_t> seen = cuda::sim::twins::candidates(g, p.x(), p.y(), p.z(), reach);
      ASSERT_TRUE(std::is_sorted(seen.begin(), seen.end()));
      ASSERT_TRUE(std::adjacent_find(seen.begin(), seen.end()) == seen.end()) << "an index visited twice";
      for (uint32_t j = 0; j < points.size(); ++j) {
        if ((points[j] - p).norm() >= reach) continue;
        ASSERT_TRUE(std::binary_search(seen.begin(), seen.end(), j))
            << "point " << j << " within reach missed, x split in " << splits;
      }
      visited += seen.size();
      // What a search of the whole box of cells in reach would visit.
      auto along = [&](float x, int a) {
        return std::clamp(static_cast<int>(std::floor((x - g.origin[a]) / side[a])), 0, dims[a] - 1);
      };
      for (const Vector3f& x : points) {
        bool inside = true;
        for (int a = 0; a < 3; ++a) inside &= along(x[a], a) >= along(p[a] - reach, a) && along(x[a], a) <= along(p[a] + reach, a);
        cube += inside;
      }
    }
    std::printf("grid search, x split in %d: %zu candidates visited, against %zu in the boxes of cells in reach\n",
                splits, visited, cube);
    EXPECT_LT(visited, cube) << "no cell was skipped";
  }
}

// The cell starts searched from the last sort's (cell_start.cuh) are the
// binary search's, whatever the guess: near, far, past the end, garbage.
TEST(CudaTwins, CellStartFromAnyGuessIsTheLowerBound) {
  std::mt19937 rng(5);
  int checked = 0, far = 0;
  for (const int n : {0, 1, 2, 3, 7, 64, 1000, 4099}) {
    // Runs of one key, with gaps (empty cells) of up to 40 keys between them.
    std::vector<uint32_t> keys;
    uint32_t key = rng() % 3;
    while (static_cast<int>(keys.size()) < n) {
      const int run = 1 + static_cast<int>(rng() % 9);
      for (int r = 0; r < run && static_cast<int>(keys.size()) < n; ++r) keys.push_back(key);
      key += 1 + (rng() % 4 == 0 ? rng() % 40 : 0);
    }
    const uint32_t last = keys.empty() ? 0 : keys.back();
    for (uint32_t c = 0; c <= last + 2; ++c) {
      const uint32_t want = static_cast<uint32_t>(std::lower_bound(keys.begin(), keys.end(), c) - keys.begin());
      std::vector<uint32_t> guesses = {want, 0, static_cast<uint32_t>(n), static_cast<uint32_t>(n) + 5, 0xffffffffu,
                                       static_cast<uint32_t>(rng())};
      for (int off = 1; off <= 70; off = off * 2 + 1) {
        guesses.push_back(want + off);
        guesses.push_back(want >= static_cast<uint32_t>(off) ? want - off : 0);
      }
      for (const uint32_t guess : guesses) {
        ASSERT_EQ(cuda::sim::twins::lower_bound_from(keys, c, guess), want)
            << "n " << n << ", key " << c << ", guess " << guess;
        ++checked;
        if (guess > want + 8 || guess + 8 < want) ++far;
      }
    }
  }
  EXPECT_GT(far, 1000);
  std::printf("%d searches, %d from guesses more than 8 places off\n", checked, far);
}

// The contact projection of one particle, the wall slide included, against the
// CPU's: balls crossing the tank's wall and floor, particles in and around
// them, random velocities. Same position and velocity (to rounding), same
// verdict on penetration, and the slide's cases are among them.
TEST(CudaTwins, ContactProjectionMatchesTheCpu) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  sim::SimParameters p;
  p.spacing = 0.01f;
  p.friction = 0.3f;
  p.restitution = 0.2f;
  cuda::sim::DeviceParams c{};
  c.spacing = p.spacing;
  c.friction = p.friction;
  c.restitution = p.restitution;
  const sim::Aabb container{Vector3f(0, 0, 0), Vector3f(0.2f, 0.1f, 0.2f)};
  int checked = 0, slid = 0, penetrating = 0;
  for (int pose = 0; pose < 40; ++pose) {
    sim::Solid ball;
    ball.type = sim::SolidType::sphere;
    ball.radius = 0.025f + 0.01f * (u(rng) + 1.0f);
    // Through the side wall y = 0.1 and the floor, by up to 1.5 cm.
    ball.t_world_solid = Vector3f(0.1f + 0.05f * u(rng), 0.1f - ball.radius + 0.0075f * (u(rng) + 1.0f),
                                  ball.radius - 0.0075f * (u(rng) + 1.0f));
    ball.linear_velocity = Vector3f(u(rng), u(rng), u(rng));
    const std::vector<sim::Solid> solids{ball};
    const sim::Boundaries b{container, solids, nullptr};
    cuda::sim::DeviceBoundaries d{};
    for (int a = 0; a < 3; ++a) d.lo[a] = container.min[a], d.hi[a] = container.max[a];
    d.solid_count = 1;
    d.solids[0] = cuda::sim::device_solid(ball);
    for (int k = 0; k < 200; ++k) {
      Vector3f x = ball.t_world_solid + 1.2f * ball.radius * Vector3f(u(rng), u(rng), u(rng));
      x = x.cwiseMax(container.min).cwiseMin(container.max);
      Vector3f v = Vector3f(u(rng), u(rng), u(rng));
      const float x0[3] = {x.x(), x.y(), x.z()}, v0[3] = {v.x(), v.y(), v.z()};
      const bool before_inside = sim::Penetrates(x, b);
      const bool touched = sim::ResolveContact(x, v, p, b);
      const cuda::sim::twins::ContactResult g = cuda::sim::twins::resolve_contact_at(d, c, x0, v0);
      ASSERT_EQ(g.touched, touched) << "pose " << pose << ", particle " << k;
      ASSERT_EQ(g.penetrates, sim::Penetrates(x, b)) << "pose " << pose << ", particle " << k;
      for (int a = 0; a < 3; ++a) {
        ASSERT_NEAR(g.x[a], x[a], 2e-6f) << "pose " << pose << ", particle " << k << ", axis " << a;
        ASSERT_NEAR(g.v[a], v[a], 2e-5f) << "pose " << pose << ", particle " << k << ", axis " << a;
      }
      slid += before_inside && !sim::Penetrates(x, b) && (x.y() >= container.max.y() - 2e-5f || x.z() <= 2e-5f);
      penetrating += sim::Penetrates(x, b);
      ++checked;
    }
  }
  std::printf("contact twins: %d particles, %d slid out along a wall, %d left inside\n", checked, slid, penetrating);
  EXPECT_GT(slid, 50) << "too few particles pinned against a wall to test the slide";
}
