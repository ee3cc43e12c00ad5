// The solver's physical validation (issue 3) as checks over any backend:
// sim_physics_test runs them on the CPU, cuda_sim_test on the GPU (issue 14),
// so both are held to the same scenes and the same bounds. Each check is sized
// to finish in well under a minute on two cores in RelWithDebInfo (CPU).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "sim/simulation.hpp"

namespace arfluid::sim::validation {

using Eigen::Vector3f;

// Least-squares slope of y over x.
inline double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= x.size();
  my /= y.size();
  double num = 0, den = 0;
  for (size_t i = 0; i < x.size(); ++i) num += (x[i] - mx) * (y[i] - my), den += (x[i] - mx) * (x[i] - mx);
  return num / den;
}

inline double kinetic_energy(const Simulation& sim) {
  double ke = 0;
  for (const Vector3f& v : sim.velocities()) ke += 0.5 * v.squaredNorm();
  return ke;
}

// ---- Scenes -----------------------------------------------------------------

// Column of width a = 0.1 m and height 2a at the left of a 6a x 3a tank, a thin
// slab four particles deep between walls.
inline SceneDesc dam_break() {
  const float a = 0.1f;
  SceneDesc s;
  s.particle_spacing = 0.01f;
  s.rate = 240;
  s.container = {Vector3f(0, 0, 0), Vector3f(6 * a, 0.04f, 3 * a)};
  s.blocks = {{Vector3f(0, 0, 0), Vector3f(a, 0.04f, 2 * a)}};
  return s;
}

// A tank 0.2 x 0.1 x 0.2 m filled to half its height.
inline SceneDesc tank(float spacing = 0.01f) {
  SceneDesc s;
  s.particle_spacing = spacing;
  s.container = {Vector3f(0, 0, 0), Vector3f(0.2f, 0.1f, 0.2f)};
  s.blocks = {{Vector3f(0, 0, 0), Vector3f(0.2f, 0.1f, 0.1f)}};
  return s;
}

// A block of liquid of the given half extents, no gravity, far from the walls.
inline SceneDesc drop(const Vector3f& half) {
  SceneDesc s;
  s.particle_spacing = 0.01f;
  s.gravity = Vector3f::Zero();
  s.container = {Vector3f(-0.2f, -0.2f, -0.2f), Vector3f(0.2f, 0.2f, 0.2f)};
  s.blocks = {{-half, half}};
  return s;
}

// A ball of radius 3 cm driven through the tank at 1 m/s and back.
inline SceneDesc tank_with_driven_ball() {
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

// The tank with a ball pushed fast from its middle through the side wall
// y = 0.1 and the floor (to `to`, in `seconds`), held there 0.1 s, and back
// (as a hand-held tool can be: nothing stops a hand).
inline SceneDesc tank_with_ball_pushed_through_wall(float radius, const Vector3f& to, double seconds) {
  SceneDesc s = tank(0.01f);
  SolidDesc ball;
  ball.type = SolidType::sphere;
  ball.radius = radius;
  const Vector3f middle(0.1f, 0.05f, 0.05f);
  ball.path = {{0.0, middle, Eigen::Quaternionf::Identity()},
               {seconds, to, Eigen::Quaternionf::Identity()},
               {seconds + 0.1, to, Eigen::Quaternionf::Identity()},
               {seconds + 0.3, middle, Eigen::Quaternionf::Identity()}};
  ball.position = middle;
  s.solids = {ball};
  return s;
}

// The dam break with a box driven through it, turning: the solids' rotation
// and rigid velocity in every pass.
inline SceneDesc dam_break_with_turning_box() {
  SceneDesc s = dam_break();
  SolidDesc box;
  box.type = SolidType::box;
  box.half_extents = Vector3f(0.03f, 0.01f, 0.03f);
  box.path = {{0.0, Vector3f(0.3f, 0.02f, 0.04f), Eigen::Quaternionf::Identity()},
              {0.2, Vector3f(0.2f, 0.02f, 0.05f), Eigen::Quaternionf(Eigen::AngleAxisf(0.8f, Vector3f::UnitY()))}};
  box.position = box.path[0].position;
  s.solids = {box};
  return s;
}

// A small dam break with viscoelastic springs and a box driven through it, turning.
inline SceneDesc springs_and_moving_box() {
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

// ---- Reference data ---------------------------------------------------------

// The Martin & Moyce 1952 front positions (T, Z) with T in [1.5, 4], from the
// repository's tests/data (ARFLUID_SOURCE_DIR is set by CMake to the source tree).
struct FrontSeries {
  std::string path;
  std::vector<double> T, Z;
  size_t rows = 0;
};

inline FrontSeries read_martin_moyce_1952() {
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

// ---- Checks -----------------------------------------------------------------

// The dam break's front Z = x_front/a against T = t sqrt(2g/a): its slope over
// T in [1.5, 4] within 25 % of the experiment's.
inline void dam_break_front_matches_martin_moyce_1952(const BackendFactory& backend) {
  const FrontSeries data = read_martin_moyce_1952();
  ASSERT_GE(data.T.size(), 4u) << "cannot read " << data.path;
  const double experiment = slope(data.T, data.Z);
  const float a = 0.1f, g = 9.81f;
  Simulation sim(dam_break(), "dam break", backend);
  std::vector<double> T, Z;
  while (true) {
    ASSERT_TRUE(sim.step()) << sim.backend().name();
    float front = 0;
    for (const Vector3f& x : sim.positions()) front = std::max(front, x.x());
    const double Tn = sim.time_s() * std::sqrt(2 * g / a);
    if (Tn >= 1.5 && Tn <= 4.0) T.push_back(Tn), Z.push_back(front / a);
    if (Tn > 4.0) break;
  }
  const double simulated = slope(T, Z);
  ::testing::Test::RecordProperty("simulated_slope", std::to_string(simulated));
  std::printf("dam break on %s: front slope %.3f, Martin & Moyce %.3f\n", sim.backend().name(), simulated, experiment);
  EXPECT_NEAR(simulated, experiment, 0.25 * experiment) << sim.backend().name() << ": front slope dZ/dT over T in [1.5, 4]";
}

// The tank settles: no particle ever leaves it, kinetic energy decays, the
// interior sits at rest density and the free surface is level.
inline void tank_at_rest_settles(const BackendFactory& backend) {
  Simulation sim(tank(0.01f), "tank", backend);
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
    ASSERT_TRUE(sim.step()) << sim.backend().name();
    ASSERT_EQ(sim.last_step().penetrations, 0u) << "step " << step;
    ASSERT_EQ(sim.penetrations(), 0u) << "step " << step;
    ke[(step - 1) / kWindow] += kinetic_energy(sim) / kWindow;
  }
  const double first = ke.front() / sim.particle_count();
  const double settled = std::accumulate(ke.end() - 4, ke.end(), 0.0) / 4 / sim.particle_count();
  ::testing::Test::RecordProperty("ke_first_window", std::to_string(first));
  ::testing::Test::RecordProperty("ke_last_second", std::to_string(settled));
  EXPECT_LT(settled, first / 10) << sim.backend().name();
  EXPECT_LT(settled, 2e-4) << sim.backend().name() << ": mean KE per unit mass (J/kg) over the last second";

  // Interior: more than h from every wall and below the surface layer. Its
  // density is the hydrostatic compression g (H − z) / c² (c the liquid's
  // sound speed, H the fill height), up to 2 % particle by particle (the
  // liquid is not a lattice: without the near pressure's rigidity its
  // particles settle disordered).
  const float g = p.gravity.norm(), c2 = p.sound_speed * p.sound_speed;
  double sum = 0, sum_dev = 0;
  int count = 0;
  float worst = 0, worst_dev = 0;
  for (size_t i = 0; i < sim.particle_count(); ++i) {
    const Vector3f x = sim.positions()[i];
    if (x.x() < p.h || x.x() > 0.2f - p.h || x.y() < p.h || x.y() > 0.1f - p.h || x.z() < p.h || x.z() > 0.1f - 2 * p.h) continue;
    const float rel = sim.densities()[i] / p.rest_density - 1.0f;
    const float dev = rel - g * (0.1f - x.z()) / c2;
    sum += rel;
    sum_dev += dev;
    worst = std::max(worst, std::abs(rel));
    worst_dev = std::max(worst_dev, std::abs(dev));
    ++count;
  }
  std::printf("tank at rest on %s: KE first window %.3g, last second %.3g J/kg; interior density mean %+.4f worst %.4f, "
              "from hydrostatic mean %+.4f worst %.4f (%d particles)\n",
              sim.backend().name(), first, settled, sum / count, worst, sum_dev / count, worst_dev, count);
  ASSERT_GT(count, 50);
  EXPECT_LT(std::abs(sum / count), 0.03) << sim.backend().name() << ": mean interior density vs rest";
  EXPECT_LT(std::abs(sum_dev / count), 0.005) << sim.backend().name() << ": mean interior density vs hydrostatic";
  EXPECT_LT(worst_dev, 0.02) << sim.backend().name() << ": worst interior density vs hydrostatic";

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
  EXPECT_LE(*hi - *lo, p.spacing) << sim.backend().name() << ": surface height spread";
}

inline Vector3f centroid(const Simulation& sim) {
  Vector3f c = Vector3f::Zero();
  for (const Vector3f& x : sim.positions()) c += x;
  return c / static_cast<float>(sim.particle_count());
}

inline double gyration_ratio(const Simulation& sim) {
  const Vector3f c = centroid(sim);
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const Vector3f& x : sim.positions()) m += (x - c).cast<double>() * (x - c).cast<double>().transpose();
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues();
  return std::sqrt(ev.maxCoeff() / ev.minCoeff());
}

// Farthest particle over the radius of the sphere of equal volume.
inline double corner_ratio(const Simulation& sim) {
  const Vector3f c = centroid(sim);
  float rmax = 0;
  for (const Vector3f& x : sim.positions()) rmax = std::max(rmax, (x - c).norm());
  const double r_eq = std::cbrt(3.0 * sim.particle_count() / (4.0 * M_PI)) * sim.parameters().spacing;
  return rmax / r_eq;
}

// No gravity: surface tension (the CSF of surface_tension.hpp, and what is
// left of the negative pressure of Clavet's density term at the surface)
// pulls a cube of liquid towards a sphere. A cube's principal
// radii of gyration are already equal, so the cube is also judged by its corners.
inline void drop_cube_relaxes_towards_a_sphere(const BackendFactory& backend) {
  Simulation sim(drop(Vector3f::Constant(0.05f)), "drop", backend);
  const double corners_before = corner_ratio(sim);
  for (int step = 0; step < 120; ++step) ASSERT_TRUE(sim.step()) << sim.backend().name();
  ::testing::Test::RecordProperty("gyration_ratio", std::to_string(gyration_ratio(sim)));
  std::printf("drop on %s: gyration ratio %.3f, corners %.3f -> %.3f\n", sim.backend().name(), gyration_ratio(sim),
              corners_before, corner_ratio(sim));
  EXPECT_LT(gyration_ratio(sim), 1.15) << sim.backend().name() << ": largest/smallest principal radius of gyration";
  EXPECT_LT(corner_ratio(sim), 1.0 + 0.5 * (corners_before - 1.0))
      << sim.backend().name() << ": corners " << corners_before << " -> " << corner_ratio(sim);
}

// Two fast pushes of a ball through the tank's side wall and floor: the
// particles it pins against the walls slide out along them, so none is left
// inside it or outside the tank (2-4 were, with the projections alone).
inline void ball_pushed_through_wall_leaves_no_particle_inside(const BackendFactory& backend) {
  struct Push {
    float radius;
    Vector3f to;
    double seconds;
  };
  for (const Push& push : {Push{0.03f, Vector3f(0.1f, 0.09f, 0.025f), 0.05}, Push{0.025f, Vector3f(0.1f, 0.09f, 0.02f), 0.03}}) {
    Simulation sim(tank_with_ball_pushed_through_wall(push.radius, push.to, push.seconds), "ball through the wall", backend);
    uint64_t contacts = 0;
    for (int step = 1; step <= 60; ++step) {
      sim.drive_solids_by_path();
      ASSERT_TRUE(sim.step()) << sim.backend().name() << ": NaN at step " << step;
      contacts += sim.last_step().contacts;
      ASSERT_EQ(sim.last_step().penetrations, 0u) << sim.backend().name() << ": ball of radius " << push.radius << ", step " << step;
    }
    EXPECT_GT(contacts, 1000u) << sim.backend().name() << ": the ball should have pressed particles against the walls";
  }
}

// The ball driven through the tank at 1 m/s and back: no particle is ever
// inside it or outside the tank, nothing goes non-finite, the liquid is stirred.
inline void ball_driven_through_tank_never_penetrated(const BackendFactory& backend) {
  const SceneDesc s = tank_with_driven_ball();
  Simulation sim(s, "ball", backend);
  EXPECT_GT(sim.parameters().reference_speed, 1.0f);
  uint64_t contacts = 0;
  float peak_speed = 0;
  for (int step = 1; step <= 36; ++step) {
    sim.drive_solids_by_path();
    ASSERT_TRUE(sim.step()) << sim.backend().name() << ": NaN at step " << step;
    const Vector3f centre = sim.solid(0).t_world_solid;
    EXPECT_NEAR(centre.x(), static_cast<float>(s.solids[0].path[0].position.x() +
                                               (sim.time_s() <= 0.1 ? sim.time_s() : std::max(0.0, 0.2 - sim.time_s()))),
                1e-4f);
    ASSERT_EQ(sim.last_step().penetrations, 0u) << "step " << step;
    for (const Vector3f& x : sim.positions()) {
      ASSERT_GE((x - centre).norm(), 0.03f) << sim.backend().name() << ": inside the ball at step " << step;
      ASSERT_TRUE((x.array() >= s.container.min.array()).all() && (x.array() <= s.container.max.array()).all())
          << sim.backend().name() << ": outside the tank at step " << step;
    }
    contacts += sim.last_step().contacts;
    peak_speed = std::max(peak_speed, sim.last_step().max_speed);
  }
  ::testing::Test::RecordProperty("peak_speed", std::to_string(peak_speed));
  // Projections are counted per substep: fewer and longer substeps since the two-pass relaxation count fewer (83).
  EXPECT_GT(contacts, 50u) << sim.backend().name() << ": the ball should have pushed liquid";
  EXPECT_GT(peak_speed, 0.5f) << sim.backend().name() << ": the liquid should have been stirred";
}

}  // namespace arfluid::sim::validation
