// Invariants of the solver's parts, quick enough for the sanitizer builds:
// SDFs, keyframe paths, Harada wall weights against the interior lattice,
// momentum conservation of the symmetric pair terms, neighbour lists against
// brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "sim/clavet2005.hpp"
#include "sim/neighbour_grid.hpp"
#include "sim/simulation.hpp"
#include "sim/solid_path.hpp"

using namespace arfluid::sim;
using Eigen::Vector3f;

TEST(SimCore, SignedDistances) {
  Solid s;
  s.type = SolidType::sphere;
  s.radius = 0.1f;
  s.t_world_solid = Vector3f(1, 0, 0);
  EXPECT_NEAR(s.sample(Vector3f(1.3f, 0, 0)).distance, 0.2f, 1e-6f);
  EXPECT_NEAR(s.sample(Vector3f(1, 0, 0.05f)).distance, -0.05f, 1e-6f);
  EXPECT_TRUE(s.sample(Vector3f(1, 0.5f, 0)).normal.isApprox(Vector3f::UnitY()));

  s.type = SolidType::box;
  s.half_extents = Vector3f(0.1f, 0.2f, 0.3f);
  s.t_world_solid = Vector3f::Zero();
  s.R_world_solid = Eigen::AngleAxisf(float(M_PI / 2), Vector3f::UnitZ()).toRotationMatrix();  // local x -> world y
  EXPECT_NEAR(s.sample(Vector3f(0, 0.15f, 0)).distance, 0.05f, 1e-6f);
  EXPECT_TRUE(s.sample(Vector3f(0, 0.15f, 0)).normal.isApprox(Vector3f::UnitY(), 1e-5f));
  EXPECT_NEAR(s.sample(Vector3f(0, 0, 0.25f)).distance, -0.05f, 1e-6f);
  EXPECT_TRUE(s.sample(Vector3f(0, 0, 0.25f)).normal.isApprox(Vector3f::UnitZ(), 1e-5f));
  EXPECT_NEAR(s.sample(Vector3f(0.3f, 0.2f, 0.3f)).distance, std::sqrt(0.1f * 0.1f + 0.1f * 0.1f), 1e-5f);

  s.type = SolidType::capsule;
  s.radius = 0.05f;
  s.half_length = 0.2f;
  s.R_world_solid.setIdentity();
  EXPECT_NEAR(s.sample(Vector3f(0.1f, 0, 0.1f)).distance, 0.05f, 1e-6f);
  EXPECT_NEAR(s.sample(Vector3f(0, 0, 0.35f)).distance, 0.1f, 1e-6f);
  EXPECT_TRUE(s.sample(Vector3f(0, 0, 0.35f)).normal.isApprox(Vector3f::UnitZ()));
}

TEST(SimCore, RigidVelocityAtAPoint) {
  Solid s;
  s.t_world_solid = Vector3f(1, 0, 0);
  s.linear_velocity = Vector3f(0, 0, 1);
  s.angular_velocity = Vector3f(0, 0, 2);
  EXPECT_TRUE(s.velocity_at(Vector3f(2, 0, 0)).isApprox(Vector3f(0, 2, 1)));
}

TEST(SimCore, PathInterpolatesAndHolds) {
  SolidDesc d;
  d.position = Vector3f(9, 9, 9);
  EXPECT_TRUE(pose_at(d, 3.0).translation().isApprox(Vector3f(9, 9, 9)));
  d.path = {{1.0, Vector3f(0, 0, 0), Eigen::Quaternionf::Identity()},
            {2.0, Vector3f(2, 0, 0), Eigen::Quaternionf(Eigen::AngleAxisf(float(M_PI / 2), Vector3f::UnitZ()))}};
  EXPECT_TRUE(pose_at(d, 0.0).translation().isApprox(Vector3f(0, 0, 0)));
  EXPECT_TRUE(pose_at(d, 1.5).translation().isApprox(Vector3f(1, 0, 0)));
  const Eigen::AngleAxisf half(Eigen::Matrix3f(pose_at(d, 1.5).linear()));
  EXPECT_NEAR(half.angle(), M_PI / 4, 1e-5);
  EXPECT_TRUE(pose_at(d, 5.0).translation().isApprox(Vector3f(2, 0, 0)));
}

// Harada's wall weight makes a lattice against the walls as dense as the interior.
TEST(SimCore, WallWeightGivesRestDensityAtTheWalls) {
  SceneDesc s;
  s.particle_spacing = 0.01f;
  s.container = {Vector3f(0, 0, 0), Vector3f(0.1f, 0.1f, 0.2f)};
  s.blocks = {{Vector3f(0, 0, 0), Vector3f(0.1f, 0.1f, 0.1f)}};
  Simulation sim(s, "wall weight");
  const float rho0 = sim.parameters().rest_density;
  EXPECT_NEAR(rho0, 2.673f, 1e-3f);
  int checked = 0;
  for (size_t i = 0; i < sim.particle_count(); ++i) {
    const Vector3f x = sim.positions()[i];
    if (x.z() > 0.1f - 2 * sim.parameters().h) continue;  // the free surface lacks neighbours by design
    // Faces and edges are exact; the octant behind three walls (corners) is left out.
    const float h = sim.parameters().h;
    const int walls = (std::min(x.x(), 0.1f - x.x()) < h) + (std::min(x.y(), 0.1f - x.y()) < h) + (x.z() < h);
    EXPECT_NEAR(sim.densities()[i] / rho0, 1.0f, walls == 3 ? 1e-2f : 1e-3f) << "at " << x.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

// Viscosity impulses, relaxation and springs are symmetric pair terms: without
// gravity or walls in reach, total momentum is conserved (to float round-off of
// the large, cancelling pair sums: springs are the stiffest of them; and since
// the pressure's zero lies above ρ0, every interior particle pushes on its
// neighbours with a pressure of −k (ρ_P − ρ0), cancelling pair by pair: 1.35e-6
// of the speed sum measured since issue 18, over the 1e-6 bound of before).
namespace {

void expect_momentum_conserved(bool springs, double tolerance) {
  SceneDesc s;
  s.particle_spacing = 0.01f;
  s.gravity = Vector3f::Zero();
  s.container = {Vector3f(-1, -1, -1), Vector3f(1, 1, 1)};
  s.blocks = {{Vector3f(-0.04f, -0.04f, -0.04f), Vector3f(0.04f, 0.04f, 0.04f)}};
  s.fluid.springs = springs;
  Simulation sim(s, "momentum");
#ifdef ARFLUID_ASAN
  const int substeps = 4;
#else
  const int substeps = 20;
#endif
  for (int k = 0; k < substeps; ++k) sim.substep(1e-3f);
  // Started at rest: cohesion and pressure move particles, the sum stays zero.
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double speed_sum = 0;
  for (const Vector3f& v : sim.velocities()) p += v.cast<double>(), speed_sum += v.norm();
  EXPECT_GT(speed_sum, 1e-3) << "nothing moved: the test would prove nothing";
  EXPECT_LT(p.norm(), tolerance * speed_sum);
}

}  // namespace

TEST(SimCore, PairTermsConserveMomentum) { expect_momentum_conserved(false, 5e-6); }
TEST(SimCore, SpringsConserveMomentum) { expect_momentum_conserved(true, 1e-4); }

// The solver's neighbour lists (four candidates at a time, branch-free append)
// hold exactly the other particles within the radius, padded with the
// sentinel index to whole vectors of four, and count what did not fit.
static void expect_lists_match_brute_force(int lanes) {
  const Vector3f lo(0, 0, 0), hi(0.3f, 0.2f, 0.25f);
  std::mt19937 rng(7);
  std::vector<Vector3f> points(3000);
  for (Vector3f& p : points) {
    for (int a = 0; a < 3; ++a) p[a] = std::uniform_real_distribution<float>(lo[a], hi[a])(rng);
  }
  // A clump denser than any list can hold, to exercise the overflow slot.
  for (int k = 0; k < 150; ++k) points.push_back(Vector3f(0.15f, 0.1f, 0.1f) + 1e-4f * Vector3f::Constant(static_cast<float>(k % 7)));
  const float radius = 0.03f;
  // The solver's layout: sorted by cell, so that the grid's order is the identity.
  NeighbourGrid grid;
  grid.build(points, 0.5f * radius, lo, hi);
  FluidState s;
  s.resize(points.size(), false);
  for (size_t k = 0; k < points.size(); ++k) s.x[k] = points[grid.sorted_ids[k]];
  grid.build(s.x, 0.5f * radius, lo, hi);
  uint64_t overflow = 0;
  BuildNeighbourLists(s, grid, radius, overflow, lanes);

  uint64_t expected_overflow = 0;
  for (uint32_t i = 0; i < s.size(); ++i) {
    std::vector<uint32_t> truth;
    for (uint32_t j = 0; j < s.size(); ++j) {
      if (j != i && (s.x[j] - s.x[i]).squaredNorm() < radius * radius) truth.push_back(j);
    }
    const int count = s.neighbour_count[i];
    const uint32_t* list = &s.neighbours[static_cast<size_t>(i) * kNeighbourSlots];
    std::vector<uint32_t> got(list, list + count);
    std::sort(got.begin(), got.end());
    ASSERT_EQ(std::adjacent_find(got.begin(), got.end()), got.end()) << "a neighbour listed twice, particle " << i;
    if (truth.size() <= static_cast<size_t>(kMaxNeighbours)) {
      ASSERT_EQ(got, truth) << "particle " << i;
    } else {
      ASSERT_EQ(count, kMaxNeighbours);
      ASSERT_TRUE(std::includes(truth.begin(), truth.end(), got.begin(), got.end())) << "particle " << i;
      expected_overflow += truth.size() - kMaxNeighbours;
    }
    for (int k = count; k % 4 != 0; ++k) ASSERT_EQ(list[k], s.size()) << "padding (the sentinel) of particle " << i;
  }
  EXPECT_GT(expected_overflow, 0u) << "the clump should overflow some lists";
  EXPECT_EQ(overflow, expected_overflow);
  // The sixteen-lane build keeps the grid's order: the same list, index for index.
  if (lanes == 16) {
    FluidState four = s;
    uint64_t overflow4 = 0;
    BuildNeighbourLists(four, grid, radius, overflow4, 4);
    EXPECT_EQ(overflow4, overflow);
    for (uint32_t i = 0; i < s.size(); ++i) {
      ASSERT_EQ(four.neighbour_count[i], s.neighbour_count[i]) << "particle " << i;
      const size_t at = static_cast<size_t>(i) * kNeighbourSlots;
      const int padded = (s.neighbour_count[i] + 3) / 4 * 4;
      for (int k = 0; k < padded; ++k) ASSERT_EQ(four.neighbours[at + k], s.neighbours[at + k]) << "particle " << i << " slot " << k;
    }
  }
}

TEST(SimCore, NeighbourListsMatchBruteForce) { expect_lists_match_brute_force(4); }

TEST(SimCore, SixteenLaneNeighbourListsAreTheFourLaneOnes) {
  if (widest_lanes() < 16) GTEST_SKIP() << "this CPU has no AVX-512F: only the four-lane build runs here";
  expect_lists_match_brute_force(16);
}
