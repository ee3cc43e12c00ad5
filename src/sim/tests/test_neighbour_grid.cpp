// NeighbourGrid against brute force: every particle within the radius is
// visited exactly once, the counting sort is a stable permutation, points
// outside the bounds are clamped in, and rebuilds do not reallocate.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "sim/neighbour_grid.hpp"

using arfluid::sim::NeighbourGrid;
using Eigen::Vector3f;

namespace {

std::vector<Vector3f> random_points(size_t n, const Vector3f& lo, const Vector3f& hi, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Vector3f> p(n);
  for (auto& x : p) {
    for (int a = 0; a < 3; ++a) x[a] = std::uniform_real_distribution<float>(lo[a], hi[a])(rng);
  }
  return p;
}

void expect_matches_brute_force(const std::vector<Vector3f>& pts, const NeighbourGrid& grid,
                                const std::vector<Vector3f>& queries, float radius) {
  for (const Vector3f& q : queries) {
    std::vector<uint32_t> visited;
    grid.for_each_near(q, radius, [&](uint32_t j) { visited.push_back(j); });
    std::vector<uint32_t> sorted = visited;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "a particle visited twice";
    for (uint32_t j = 0; j < pts.size(); ++j) {
      if ((pts[j] - q).norm() <= radius) {
        EXPECT_TRUE(std::binary_search(sorted.begin(), sorted.end(), j)) << "missed particle " << j;
      }
    }
  }
}

}  // namespace

TEST(NeighbourGrid, CountingSortIsAStablePermutationByCell) {
  const Vector3f lo(-0.3f, 0.0f, 0.1f), hi(0.5f, 0.4f, 0.6f);
  const auto pts = random_points(5000, lo, hi, 1);
  NeighbourGrid g;
  g.build(pts, 0.05f, lo, hi);
  EXPECT_EQ(g.dims, Eigen::Vector3i(16, 8, 10));
  ASSERT_EQ(g.cell_start.size(), static_cast<size_t>(g.dims.prod()) + 1);
  EXPECT_EQ(g.cell_start.front(), 0u);
  EXPECT_EQ(g.cell_start.back(), pts.size());
  std::vector<int> seen(pts.size(), 0);
  for (uint32_t c = 0; c + 1 < g.cell_start.size(); ++c) {
    ASSERT_LE(g.cell_start[c], g.cell_start[c + 1]);
    for (uint32_t s = g.cell_start[c]; s < g.cell_start[c + 1]; ++s) {
      const uint32_t id = g.sorted_ids[s];
      ++seen[id];
      EXPECT_EQ(g.particle_cell[id], c);
      const Eigen::Vector3i cc = g.cell_of(pts[id]);
      EXPECT_EQ(g.linear(cc.x(), cc.y(), cc.z()), c);
      if (s > g.cell_start[c]) {
        EXPECT_LT(g.sorted_ids[s - 1], id) << "order within a cell is by index";
      }
    }
  }
  for (int n : seen) EXPECT_EQ(n, 1);
}

TEST(NeighbourGrid, ForEachNearMatchesBruteForce) {
  const Vector3f lo(0, 0, 0), hi(1, 0.5f, 0.5f);
  const auto pts = random_points(4000, lo, hi, 2);
  const auto queries = random_points(300, lo - Vector3f::Constant(0.1f), hi + Vector3f::Constant(0.1f), 3);
  NeighbourGrid g;
  g.build(pts, 0.04f, lo, hi);
  expect_matches_brute_force(pts, g, queries, 0.04f);   // radius = cell: 27 cells
  expect_matches_brute_force(pts, g, queries, 0.1f);    // radius > cell: 125+ cells
  expect_matches_brute_force(pts, g, queries, 0.013f);  // radius < cell
}

TEST(NeighbourGrid, PointsOutsideTheBoundsAreClampedIn) {
  const Vector3f lo(0, 0, 0), hi(1, 1, 1);
  std::vector<Vector3f> pts = random_points(2000, lo, hi, 4);
  pts.emplace_back(-0.5f, 0.5f, 0.5f);
  pts.emplace_back(1.7f, 1.2f, -3.0f);
  pts.emplace_back(1.05f, 0.99f, 0.99f);
  NeighbourGrid g;
  g.build(pts, 0.1f, lo, hi);
  EXPECT_EQ(g.cell_of(pts[2000]), Eigen::Vector3i(0, 5, 5));
  EXPECT_EQ(g.cell_of(pts[2001]), Eigen::Vector3i(9, 9, 0));
  expect_matches_brute_force(pts, g, {pts[2000], pts[2001], pts[2002], Vector3f(1.0f, 1.0f, 1.0f)}, 0.1f);
  EXPECT_EQ(g.cell_of(Vector3f(std::nanf(""), 0.5f, 0.5f)).x(), 0);
}

TEST(NeighbourGrid, RebuildDoesNotReallocate) {
  const Vector3f lo(0, 0, 0), hi(1, 1, 1);
  auto pts = random_points(3000, lo, hi, 5);
  NeighbourGrid g;
  g.build(pts, 0.05f, lo, hi);
  const uint32_t* ids = g.sorted_ids.data();
  const uint32_t* starts = g.cell_start.data();
  const uint32_t* cells = g.particle_cell.data();
  for (auto& p : pts) p = Vector3f(1, 1, 1) - p;
  g.build(pts, 0.05f, lo, hi);
  EXPECT_EQ(ids, g.sorted_ids.data());
  EXPECT_EQ(starts, g.cell_start.data());
  EXPECT_EQ(cells, g.particle_cell.data());
  expect_matches_brute_force(pts, g, random_points(50, lo, hi, 6), 0.05f);
}

TEST(NeighbourGrid, HugeDomainsEnlargeCellsButStayExact) {
  const Vector3f lo(0, 0, 0), hi(100, 100, 100);
  const auto pts = random_points(2000, Vector3f(0, 0, 0), Vector3f(1, 1, 1), 7);
  NeighbourGrid g;
  g.build(pts, 0.01f, lo, hi);
  EXPECT_LE(int64_t{g.dims.x()} * g.dims.y() * g.dims.z(), NeighbourGrid::kMaxCells);
  EXPECT_GT(g.cell_size, 0.01f);
  expect_matches_brute_force(pts, g, random_points(30, lo, Vector3f(1, 1, 1), 8), 0.05f);
}

TEST(NeighbourGrid, RejectsBadArguments) {
  NeighbourGrid g;
  std::vector<Vector3f> pts(1, Vector3f::Zero());
  EXPECT_THROW(g.build(pts, 0.0f, Vector3f::Zero(), Vector3f::Ones()), std::invalid_argument);
  EXPECT_THROW(g.build(pts, -1.0f, Vector3f::Zero(), Vector3f::Ones()), std::invalid_argument);
  EXPECT_THROW(g.build(pts, 0.1f, Vector3f::Ones(), Vector3f::Zero()), std::invalid_argument);
}
