// Physical validation of the CPU solver (issue 3): dam break against Martin &
// Moyce 1952, a tank at rest, a drop under surface tension, a ball driven
// through a tank (the checks in validation.hpp, shared with the CUDA backend's
// test), and what only the CPU has: its Verlet lists and determinism over
// thread counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "sim/clavet2005.hpp"
#include "sim/simulation.hpp"
#include "sim/tests/validation.hpp"

using namespace arfluid::sim;
using namespace arfluid::sim::validation;
using Eigen::Vector3f;

// The reference data ship with the repository: both series, 20 rows, and the
// front slope over T in [1.5, 4] that the dam-break test compares with.
TEST(SimPhysics, MartinMoyce1952DataIsInTheRepository) {
  ASSERT_NE(std::getenv("ARFLUID_SOURCE_DIR"), nullptr) << "ARFLUID_SOURCE_DIR is not set";
  const FrontSeries data = read_martin_moyce_1952();
  ASSERT_GT(data.rows, 0u) << "cannot read " << data.path;
  EXPECT_EQ(data.rows, 20u) << data.path;
  ASSERT_GE(data.T.size(), 4u) << data.path;
  EXPECT_NEAR(slope(data.T, data.Z), 1.37, 0.01) << "the data file changed: " << data.path;
}

// The validation checks (sim/tests/validation.hpp) on the CPU backend; the
// CUDA backend runs the same ones in cuda_sim_test.
TEST(SimPhysics, DamBreakFrontMatchesMartinMoyce1952) { dam_break_front_matches_martin_moyce_1952({}); }
TEST(SimPhysics, TankAtRestSettles) { tank_at_rest_settles({}); }
TEST(SimPhysics, DropCubeRelaxesTowardsASphere) { drop_cube_relaxes_towards_a_sphere({}); }
TEST(SimPhysics, BallDrivenThroughTankNeverPenetrated) { ball_driven_through_tank_never_penetrated({}); }

// The neighbour lists are Verlet lists (radius h + skin), rebuilt only once a
// particle may have drifted half the skin from where they were built. Before
// every pair pass of a stirred scene, every pair within h at the positions
// that pass evaluates must be in the list that pass reads (brute force over
// all pairs), and no particle may be skin/2 or more from where the lists were
// built (the condition that makes this hold in any scene).
namespace {

void expect_lists_hold_every_pair_within_h(const SceneDesc& scene, int steps, int passes_per_substep) {
  Simulation sim(scene, "lists");
  const float h2 = sim.parameters().h * sim.parameters().h;
  uint64_t passes = 0, pairs = 0, missing = 0;
  float max_drift = 0;
  std::vector<uint64_t> listed(sim.particle_count(), 0);
  sim.set_pair_pass_observer([&](PairPass, const FluidState& st, ListKind lists) {
    ++passes;
    for (uint32_t i = 0; i < st.size(); ++i) {
      // The Verlet lists' condition; a pass on the close lists has its own
      // (moved less than margin/2 since the density pass that made them), and
      // the brute-force check below covers both.
      if (lists == ListKind::verlet) max_drift = std::max(max_drift, (st.x[i] - st.x_build[i]).norm());
      const uint64_t mark = passes * st.size() + i + 1;
      const uint32_t* list = st.list(lists, i);
      for (int k = 0; k < st.list_count(lists, i); ++k) listed[list[k]] = mark;
      for (uint32_t j = 0; j < st.size(); ++j) {
        if (j == i || (st.x[j] - st.x[i]).squaredNorm() >= h2) continue;
        ++pairs;
        missing += listed[j] != mark;
      }
    }
  });
  uint64_t substeps = 0;
  for (int step = 1; step <= steps; ++step) {
    sim.drive_solids_by_path();
    ASSERT_TRUE(sim.step()) << "NaN at step " << step;
    substeps += sim.last_step().substeps;
    ASSERT_EQ(sim.last_step().neighbour_overflow, 0u) << "step " << step;
  }
  ::testing::Test::RecordProperty("list_builds", std::to_string(sim.list_builds()));
  ::testing::Test::RecordProperty("substeps", std::to_string(substeps));
  ::testing::Test::RecordProperty("max_drift_over_skin", std::to_string(max_drift / sim.list_skin()));
  EXPECT_EQ(passes, passes_per_substep * substeps);
  EXPECT_LT(max_drift, 0.5f * sim.list_skin());
  EXPECT_GT(pairs, passes * sim.particle_count() * 10) << "the check saw too few pairs to prove anything";
  EXPECT_EQ(missing, 0u) << "pairs within h missing from the lists, of " << pairs;
  // Kept across substeps, and rebuilt as the liquid moves: otherwise the check proves little.
  // (Since issue 18's two relaxation passes the driven ball rebuilds 41 times
  // in 72 substeps, 360 pair passes.)
  EXPECT_LT(sim.list_builds(), 3 * substeps / 4);
  EXPECT_GT(sim.list_builds(), 2u);
}

}  // namespace

// The ball driven through the tank: viscosity, density and displacement passes.
// Per substep: viscosity, then density and displacement twice (two relaxation passes).
TEST(SimPhysics, VerletListsHoldEveryPairWithinH) { expect_lists_hold_every_pair_within_h(tank_with_driven_ball(), 18, 5); }

// Springs too (their pass reads the Verlet lists at the predicted positions,
// and moves particles before the relaxation reads them).
TEST(SimPhysics, VerletListsHoldEveryPairWithinHWithSprings) {
  expect_lists_hold_every_pair_within_h(springs_and_moving_box(), 24, 6);
}

namespace {

struct Snapshot {
  std::vector<Vector3f> x, v;
  bool operator==(const Snapshot& o) const {
    return x.size() == o.x.size() && std::equal(x.begin(), x.end(), o.x.begin(), [](auto& a, auto& b) {
             return std::memcmp(a.data(), b.data(), sizeof(float) * 3) == 0;
           }) && std::equal(v.begin(), v.end(), o.v.begin(), [](auto& a, auto& b) {
             return std::memcmp(a.data(), b.data(), sizeof(float) * 3) == 0;
           });
  }
};

// Dam break with a moving box and viscoelastic springs: every code path.
Snapshot run_mixed_scene(int steps) {
  Simulation sim(springs_and_moving_box(), "determinism");
  for (int k = 0; k < steps; ++k) {
    sim.drive_solids_by_path();
    EXPECT_TRUE(sim.step());
  }
  Snapshot out;
  for (uint32_t id = 0; id < sim.particle_count(); ++id) {
    out.x.push_back(sim.positions()[sim.index_of_id(id)]);
    out.v.push_back(sim.velocities()[sim.index_of_id(id)]);
  }
  return out;
}

}  // namespace

TEST(SimPhysics, SameSceneTwiceIsBitIdentical) {
  const Snapshot a = run_mixed_scene(30);
  const Snapshot b = run_mixed_scene(30);
  EXPECT_TRUE(a == b);
#ifdef _OPENMP
  // And for any thread count: every particle sums its own terms in a fixed
  // order. One thread, and seven (more threads than chunks of some loops, and
  // not a divisor of the particle count), against the default.
  const int threads = omp_get_max_threads();
  for (const int other : {1, 7}) {
    if (other == threads) continue;
    omp_set_num_threads(other);
    const Snapshot c = run_mixed_scene(30);
    omp_set_num_threads(threads);
    EXPECT_TRUE(a == c) << other << " threads changed the result of " << threads;
  }
#endif
}

// The sixteen-lane list build and pair loops (AVX-512F, simd16.hpp) add the
// same terms in the same order as the four-lane ones: the same bits.
TEST(SimPhysics, SixteenLanesGiveTheFourLanesBits) {
  if (arfluid::sim::widest_lanes() < 16) GTEST_SKIP() << "this CPU has no AVX-512F: only the four-lane code runs here";
  const Snapshot sixteen = run_mixed_scene(30);
  arfluid::sim::limit_lanes(4);
  ASSERT_EQ(arfluid::sim::widest_lanes(), 4);
  const Snapshot four = run_mixed_scene(30);
  arfluid::sim::limit_lanes(16);
  EXPECT_TRUE(sixteen == four);
}
