// Physical validation of the CPU solver (issue 3): dam break against Martin &
// Moyce 1952, a tank at rest, a drop under surface tension, a ball driven
// through a tank, and determinism. Each test is sized to finish in well under a
// minute on two cores in RelWithDebInfo.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "sim/simulation.hpp"

using namespace arfluid::sim;
using Eigen::Vector3f;

namespace {

// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= x.size();
  my /= y.size();
  double num = 0, den = 0;
  for (size_t i = 0; i < x.size(); ++i) num += (x[i] - mx) * (y[i] - my), den += (x[i] - mx) * (x[i] - mx);
  return num / den;
}

double kinetic_energy(const Simulation& sim) {
  double ke = 0;
  for (const Vector3f& v : sim.velocities()) ke += 0.5 * v.squaredNorm();
  return ke;
}

SceneDesc tank(float spacing) {
  SceneDesc s;
  s.particle_spacing = spacing;
  s.container = {Vector3f(0, 0, 0), Vector3f(0.2f, 0.1f, 0.2f)};
  s.blocks = {{Vector3f(0, 0, 0), Vector3f(0.2f, 0.1f, 0.1f)}};
  return s;
}

// The Martin & Moyce 1952 front positions (T, Z) with T in [1.5, 4], from the
// repository's tests/data (ARFLUID_SOURCE_DIR is set by CMake to the source tree).
struct FrontSeries {
  std::string path;
  std::vector<double> T, Z;
  size_t rows = 0;
};

FrontSeries read_martin_moyce_1952() {
  const char* root = std::getenv("ARFLUID_SOURCE_DIR");
  FrontSeries s;
  s.path = std::string(root ? root : ".") + "/tests/data/martin_moyce_1952.csv";
  std::ifstream csv(s.path);
  if (!csv) return s;
  for (std::string line; std::getline(csv, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("series", 0) == 0) continue;
    std::stringstream ss(line);
    std::string series, t, z;
    std::getline(ss, series, ',');
    std::getline(ss, t, ',');
    std::getline(ss, z, ',');
    const double T = std::stod(t), Z = std::stod(z);
    ++s.rows;
    if (T >= 1.5 && T <= 4.0) s.T.push_back(T), s.Z.push_back(Z);
  }
  return s;
}

}  // namespace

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

// Column of width a and height 2a released at t = 0; front Z = x_front/a against
// T = t sqrt(2g/a). Thin slab, four particles deep between walls.
TEST(SimPhysics, DamBreakFrontMatchesMartinMoyce1952) {
  const FrontSeries data = read_martin_moyce_1952();
  ASSERT_GE(data.T.size(), 4u) << "cannot read " << data.path;
  const double experiment = slope(data.T, data.Z);

  const float a = 0.1f, g = 9.81f;
  SceneDesc s;
  s.particle_spacing = 0.01f;
  s.rate = 240;
  s.container = {Vector3f(0, 0, 0), Vector3f(6 * a, 0.04f, 3 * a)};
  s.blocks = {{Vector3f(0, 0, 0), Vector3f(a, 0.04f, 2 * a)}};
  Simulation sim(s, "dam break");
  std::vector<double> T, Z;
  while (true) {
    ASSERT_TRUE(sim.step());
    float front = 0;
    for (const Vector3f& x : sim.positions()) front = std::max(front, x.x());
    const double Tn = sim.time_s() * std::sqrt(2 * g / a);
    if (Tn >= 1.5 && Tn <= 4.0) T.push_back(Tn), Z.push_back(front / a);
    if (Tn > 4.0) break;
  }
  const double simulated = slope(T, Z);
  RecordProperty("simulated_slope", std::to_string(simulated));
  EXPECT_NEAR(simulated, experiment, 0.25 * experiment) << "front slope dZ/dT over T in [1.5, 4]";
}

TEST(SimPhysics, TankAtRestSettles) {
  Simulation sim(tank(0.01f), "tank");
  const SimParameters& p = sim.parameters();
  // Kinetic energy per window of 30 steps (a quarter second), averaged over
  // the window: the tank still sloshes gently, and one sample would judge
  // where in a slosh it fell rather than how far the tank has settled. After
  // about 2 s the level stops falling: it is the method's residual jiggle and
  // slosh, 4e-5 to 1.3e-4 J/kg per window (rms speed ~1–1.6 cm/s) over
  // rounding-only variants of the solver (list margins), so a bound at 1e-4
  // judged rounding. Settled = the mean over the last of 4 s; it must be a
  // tenth of the first window or less (measured: 1/25 to 1/50) and below
  // 2e-4 J/kg, rms speed 2 cm/s, 1.4 % of sqrt(2 g H).
  constexpr int kWindow = 30, kWindows = 16;
  std::vector<double> ke(kWindows, 0.0);
  for (int step = 1; step <= kWindow * kWindows; ++step) {
    ASSERT_TRUE(sim.step());
    ASSERT_EQ(sim.last_step().penetrations, 0u) << "step " << step;
    ASSERT_EQ(sim.penetrations(), 0u) << "step " << step;
    ke[(step - 1) / kWindow] += kinetic_energy(sim) / kWindow;
  }
  // Kinetic energy decays: the settled level, the mean over the last second,
  // is below a tenth of the first window, and small.
  const double first = ke.front() / sim.particle_count();
  const double settled = std::accumulate(ke.end() - 4, ke.end(), 0.0) / 4 / sim.particle_count();
  RecordProperty("ke_first_window", std::to_string(first));
  RecordProperty("ke_last_second", std::to_string(settled));
  EXPECT_LT(settled, first / 10);
  EXPECT_LT(settled, 2e-4) << "mean KE per unit mass (J/kg) over the last second";

  // Interior: more than h from every wall and below the surface layer.
  double sum = 0;
  int count = 0;
  float worst = 0;
  for (size_t i = 0; i < sim.particle_count(); ++i) {
    const Vector3f x = sim.positions()[i];
    if (x.x() < p.h || x.x() > 0.2f - p.h || x.y() < p.h || x.y() > 0.1f - p.h || x.z() < p.h || x.z() > 0.1f - 2 * p.h) continue;
    const float rel = sim.densities()[i] / p.rest_density - 1.0f;
    sum += rel;
    worst = std::max(worst, std::abs(rel));
    ++count;
  }
  ASSERT_GT(count, 50);
  EXPECT_LT(std::abs(sum / count), 0.03) << "mean interior density vs rest";
  EXPECT_LT(worst, 0.03) << "worst interior density vs rest";

  // Free surface: the top particle of every 2 x 2 spacing patch (the particles no
  // longer stand in lattice columns) lies within one spacing of the others.
  const int nx = 10, ny = 5;
  std::vector<float> top(nx * ny, -1.0f);
  for (const Vector3f& x : sim.positions()) {
    const int i = std::clamp(static_cast<int>(x.x() / 0.02f), 0, nx - 1), j = std::clamp(static_cast<int>(x.y() / 0.02f), 0, ny - 1);
    top[i + nx * j] = std::max(top[i + nx * j], x.z());
  }
  const auto [lo, hi] = std::minmax_element(top.begin(), top.end());
  EXPECT_GT(*lo, 0.0f) << "a patch is empty";
  EXPECT_LE(*hi - *lo, p.spacing) << "surface height spread";
}

// No gravity: surface tension (the negative pressure of Clavet's density term
// at the surface) pulls liquid towards a sphere. A cube's principal radii of
// gyration are already equal, so the cube is also judged by its corners
// (farthest particle over the radius of the sphere of equal volume).
namespace {

SceneDesc drop(const Vector3f& half) {
  SceneDesc s;
  s.particle_spacing = 0.01f;
  s.gravity = Vector3f::Zero();
  s.container = {Vector3f(-0.2f, -0.2f, -0.2f), Vector3f(0.2f, 0.2f, 0.2f)};
  s.blocks = {{-half, half}};
  return s;
}

Vector3f centroid(const Simulation& sim) {
  Vector3f c = Vector3f::Zero();
  for (const Vector3f& x : sim.positions()) c += x;
  return c / static_cast<float>(sim.particle_count());
}

double gyration_ratio(const Simulation& sim) {
  const Vector3f c = centroid(sim);
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const Vector3f& x : sim.positions()) m += (x - c).cast<double>() * (x - c).cast<double>().transpose();
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues();
  return std::sqrt(ev.maxCoeff() / ev.minCoeff());
}

double corner_ratio(const Simulation& sim) {
  const Vector3f c = centroid(sim);
  float rmax = 0;
  for (const Vector3f& x : sim.positions()) rmax = std::max(rmax, (x - c).norm());
  const double r_eq = std::cbrt(3.0 * sim.particle_count() / (4.0 * M_PI)) * sim.parameters().spacing;
  return rmax / r_eq;
}

}  // namespace

TEST(SimPhysics, DropCubeRelaxesTowardsASphere) {
  Simulation sim(drop(Vector3f::Constant(0.05f)), "drop");
  const double corners_before = corner_ratio(sim);
  for (int step = 0; step < 120; ++step) ASSERT_TRUE(sim.step());
  RecordProperty("gyration_ratio", std::to_string(gyration_ratio(sim)));
  EXPECT_LT(gyration_ratio(sim), 1.15) << "largest/smallest principal radius of gyration";
  EXPECT_LT(corner_ratio(sim), 1.0 + 0.5 * (corners_before - 1.0)) << "corners " << corners_before << " -> " << corner_ratio(sim);
}

// A ball of radius 3 cm driven through the tank at 1 m/s and back: no particle
// is ever inside it or outside the tank, and nothing goes non-finite.
namespace {

SceneDesc tank_with_driven_ball() {
  SceneDesc s = tank(0.01f);
  SolidDesc ball;
  ball.type = SolidType::sphere;
  ball.radius = 0.03f;
  ball.path = {{0.0, Vector3f(0.05f, 0.05f, 0.05f), Eigen::Quaternionf::Identity()},
               {0.1, Vector3f(0.15f, 0.05f, 0.05f), Eigen::Quaternionf::Identity()},
               {0.2, Vector3f(0.05f, 0.05f, 0.05f), Eigen::Quaternionf::Identity()}};
  ball.position = ball.path[0].position;
  s.solids = {ball};
  return s;
}

// Dam break with viscoelastic springs and a box driven through it, turning.
SceneDesc springs_and_moving_box() {
  SceneDesc s;
  s.particle_spacing = 0.01f;
  s.container = {Vector3f(0, 0, 0), Vector3f(0.3f, 0.05f, 0.2f)};
  s.blocks = {{Vector3f(0, 0, 0), Vector3f(0.08f, 0.05f, 0.12f)}};
  s.fluid.springs = true;
  SolidDesc box;
  box.type = SolidType::box;
  box.half_extents = Vector3f(0.02f, 0.01f, 0.02f);
  box.path = {{0.0, Vector3f(0.2f, 0.025f, 0.03f), Eigen::Quaternionf::Identity()},
              {0.2, Vector3f(0.15f, 0.025f, 0.03f), Eigen::Quaternionf(Eigen::AngleAxisf(0.5f, Vector3f::UnitY()))}};
  box.position = box.path[0].position;
  s.solids = {box};
  return s;
}

}  // namespace

TEST(SimPhysics, BallDrivenThroughTankNeverPenetrated) {
  const SceneDesc s = tank_with_driven_ball();
  Simulation sim(s, "ball");
  EXPECT_GT(sim.parameters().reference_speed, 1.0f);
  uint64_t contacts = 0;
  float peak_speed = 0;
  for (int step = 1; step <= 36; ++step) {
    sim.drive_solids_by_path();
    ASSERT_TRUE(sim.step()) << "NaN at step " << step;
    const Vector3f centre = sim.solid(0).t_world_solid;
    EXPECT_NEAR(centre.x(), static_cast<float>(s.solids[0].path[0].position.x() +
                                               (sim.time_s() <= 0.1 ? sim.time_s() : std::max(0.0, 0.2 - sim.time_s()))),
                1e-4f);
    ASSERT_EQ(sim.last_step().penetrations, 0u) << "step " << step;
    for (const Vector3f& x : sim.positions()) {
      ASSERT_GE((x - centre).norm(), 0.03f) << "inside the ball at step " << step;
      ASSERT_TRUE((x.array() >= s.container.min.array()).all() && (x.array() <= s.container.max.array()).all())
          << "outside the tank at step " << step;
    }
    contacts += sim.last_step().contacts;
    peak_speed = std::max(peak_speed, sim.last_step().max_speed);
  }
  RecordProperty("peak_speed", std::to_string(peak_speed));
  EXPECT_GT(contacts, 100u) << "the ball should have pushed liquid";
  EXPECT_GT(peak_speed, 0.5f) << "the liquid should have been stirred";
}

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
      max_drift = std::max(max_drift, (st.x[i] - st.x_build[i]).norm());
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
  EXPECT_LT(sim.list_builds(), substeps / 2);
  EXPECT_GT(sim.list_builds(), 2u);
}

}  // namespace

// The ball driven through the tank: viscosity, density and displacement passes.
TEST(SimPhysics, VerletListsHoldEveryPairWithinH) { expect_lists_hold_every_pair_within_h(tank_with_driven_ball(), 18, 3); }

// Springs too (their pass reads the Verlet lists at the predicted positions,
// and moves particles before the relaxation reads them).
TEST(SimPhysics, VerletListsHoldEveryPairWithinHWithSprings) {
  expect_lists_hold_every_pair_within_h(springs_and_moving_box(), 24, 4);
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
