// The substep rule of issue 18 (src/sim/README.md, "Time step"): the limits it
// is made of, the interior resting at ρ0 under the near pressure, the same
// liquid at two step lengths, and a ball driven faster than the liquid settles
// (1.2 m/s) never entered by a particle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/simulation.hpp"
#include "sim/tests/validation.hpp"

using namespace arfluid::sim;
using Eigen::Vector3f;

namespace {

SceneDesc tank() {
  SceneDesc s;
  s.particle_spacing = 0.01f;
  s.container = {Vector3f(0, 0, 0), Vector3f(0.2f, 0.1f, 0.2f)};
  s.blocks = {{Vector3f(0, 0, 0), Vector3f(0.2f, 0.1f, 0.1f)}};
  return s;
}

// Mean of ρ/ρ0 − 1 over the particles farther than h from every wall and below the top 2h.
double interior_density_error(const Simulation& sim, const Vector3f& lo, const Vector3f& hi, float top) {
  const SimParameters& p = sim.parameters();
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < sim.particle_count(); ++i) {
    const Vector3f x = sim.positions()[i];
    if ((x.array() < (lo.array() + p.h)).any() || (x.array() > (hi.array() - p.h)).any() || x.z() > top - 2 * p.h) continue;
    sum += sim.densities()[i] / p.rest_density - 1.0f;
    ++n;
  }
  EXPECT_GT(n, 20);
  return sum / std::max(n, 1);
}

}  // namespace

TEST(SimStepRule, LimitsAreTheMotionTheRelaxationAndTheSprings) {
  SceneDesc s = tank();
  const SimParameters p = Simulation(s, "tank").parameters();
  // At rest under gravity: ½ g Δt² = cfl·h, unless the relaxation's limit is shorter.
  const float rest = std::sqrt(2.0f * p.cfl * p.h / p.gravity.norm());
  // The relaxation: c Δt ≤ n · relaxation_cfl · h for n Chebyshev-weighted passes.
  ASSERT_EQ(p.relaxation_passes, 2);
  const float relax = static_cast<float>(p.relaxation_passes) * p.relaxation_cfl * p.h / p.sound_speed;
  EXPECT_FLOAT_EQ(substep_limit(p, 0.0f), std::min(rest, relax));
  // Fast particles: v Δt + ½ g Δt² = cfl·h.
  const float v = 20.0f * p.sound_speed;
  const float dt = substep_limit(p, v);
  EXPECT_LT(dt, relax);
  EXPECT_NEAR(v * dt + 0.5f * p.gravity.norm() * dt * dt, p.cfl * p.h, 1e-4f * p.cfl * p.h);
  // Without gravity, at rest: the relaxation alone.
  SimParameters weightless = p;
  weightless.gravity.setZero();
  EXPECT_FLOAT_EQ(substep_limit(weightless, 0.0f), relax);
  // Springs at their default stiffness are as stiff as the pressure was at c = 7 v_ref.
  s.fluid.springs = true;
  const SimParameters ps = Simulation(s, "tank with springs").parameters();
  EXPECT_NEAR(substep_limit(ps, 0.0f), ps.relaxation_cfl * ps.h / (7.0f * ps.reference_speed), 1e-3f * substep_limit(ps, 0.0f));
  // The default liquid: c = 4 v_ref, and the relaxation allows a substep 1.75 times the one c = 7 v_ref did.
  EXPECT_NEAR(p.sound_speed, 4.0f * p.reference_speed, 1e-3f * p.sound_speed);
}

// No gravity: a block of liquid is held by its surface alone; its interior
// rests near ρ0 only because the pressure's zero ρ_P takes the near pressure's
// share of the stress: without it the interior would sit 4 % below ρ0 at the
// default strengths; with it, −0.14 % measured here (−0.9 % for a 12 cm block
// after 0.5 s: the surface layer is not the uniform half-space of the derivation).
TEST(SimStepRule, WeightlessInteriorRestsAtRestDensity) {
  SceneDesc s;
  s.particle_spacing = 0.01f;
  s.gravity = Vector3f::Zero();
  s.container = {Vector3f(-0.2f, -0.2f, -0.2f), Vector3f(0.2f, 0.2f, 0.2f)};
  s.blocks = {{Vector3f::Constant(-0.05f), Vector3f::Constant(0.05f)}};
  Simulation sim(s, "drop");
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(sim.step());
  Vector3f lo = Vector3f::Constant(INFINITY), hi = Vector3f::Constant(-INFINITY);
  for (const Vector3f& x : sim.positions()) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double err = interior_density_error(sim, lo, hi, hi.z());
  std::printf("weightless block: interior density %+.4f of rest\n", err);
  ::testing::Test::RecordProperty("interior_density_error", std::to_string(err));
  EXPECT_LT(std::abs(err), 0.01);
}

// The strengths enter each substep as Δt² k, Δt σ, Δt² k_s: the liquid is the
// same at any Δt within the limits. Half the tank after 0.35 s with the default rule
// and with substeps of half the length: the same interior compression.
TEST(SimStepRule, SameCompressionAtHalfTheStep) {
  double err[2];
  int substeps[2];
  for (int pass = 0; pass < 2; ++pass) {
    SceneDesc s = tank();
    s.container.max.x() = 0.1f;
    s.blocks[0].max.x() = 0.1f;
    if (pass == 1) {
      const SimParameters defaults = derive_parameters(s);
      s.fluid.relaxation_cfl = 0.5f * defaults.relaxation_cfl;
      s.fluid.cfl = 0.5f * defaults.cfl;
    }
    Simulation sim(s, "tank");
    for (int k = 0; k < 42; ++k) ASSERT_TRUE(sim.step());
    substeps[pass] = sim.last_step().substeps;
    err[pass] = interior_density_error(sim, s.container.min, s.container.max, 0.1f);
  }
  std::printf("tank after 0.35 s: interior density %+.4f (%d substeps a step), %+.4f (%d)\n", err[0], substeps[0], err[1],
              substeps[1]);
  EXPECT_GE(substeps[1], 2 * substeps[0] - 1);
  // Hydrostatic: g H / (2 c²) on average, 1.5 % here; the two agree to a fifth of it.
  EXPECT_GT(err[0], 0.005);
  EXPECT_NEAR(err[0], err[1], 0.2 * err[0]);
}

// A 3 cm ball driven through the tank at 1.2 m/s and back: no particle is
// ever inside it or outside the tank.
TEST(SimStepRule, BallAt1Point2MetresPerSecondIsNeverEntered) {
  SceneDesc s = tank();
  SolidDesc ball;
  ball.type = SolidType::sphere;
  ball.radius = 0.03f;
  const double t = 0.12 / 1.2;
  ball.path = {{0.0, Vector3f(0.04f, 0.05f, 0.05f), Eigen::Quaternionf::Identity()},
               {t, Vector3f(0.16f, 0.05f, 0.05f), Eigen::Quaternionf::Identity()},
               {2 * t, Vector3f(0.04f, 0.05f, 0.05f), Eigen::Quaternionf::Identity()}};
  ball.position = ball.path[0].position;
  s.solids = {ball};
  Simulation sim(s, "ball");
  float peak = 0;
  for (int step = 1; step <= 36; ++step) {
    sim.drive_solids_by_path();
    ASSERT_TRUE(sim.step()) << "NaN at step " << step;
    ASSERT_EQ(sim.last_step().penetrations, 0u) << "step " << step;
    const Vector3f centre = sim.solid(0).t_world_solid;
    for (const Vector3f& x : sim.positions()) {
      ASSERT_GE((x - centre).norm(), ball.radius) << "inside the ball at step " << step;
      ASSERT_TRUE((x.array() >= s.container.min.array()).all() && (x.array() <= s.container.max.array()).all())
          << "outside the tank at step " << step;
    }
    peak = std::max(peak, sim.last_step().max_speed);
  }
  ::testing::Test::RecordProperty("peak_speed", std::to_string(peak));
  EXPECT_GT(peak, 0.6f) << "the ball should have stirred the liquid";
}

// A hand-held ball pushed fast through the tank's side wall and floor (as a
// tool can be: nothing stops a hand) leaves no particle inside it.
TEST(SimStepRule, BallPushedThroughWallAndFloorLeavesNoParticleInside) {
  validation::ball_pushed_through_wall_leaves_no_particle_inside({});
}

// The relaxation passes' strengths (Chebyshev's): they sum to one pass of full
// strength, and their product Π (1 − κ_m μ) stays in [−1/3, 1] up to
// μ = (4/3) n², n² times one pass's limit, and leaves it just beyond.
// (1 pass: p = 1 − μ, the limit 4/3 of the README's analysis.)
TEST(SimStepRule, RelaxationWeightsHoldNSquaredTheStiffness) {
  for (int n = 1; n <= 4; ++n) {
    const std::vector<float> kappa = relaxation_weights(n);
    ASSERT_EQ(kappa.size(), static_cast<size_t>(n));
    double sum = 0;
    for (float k : kappa) sum += k;
    EXPECT_NEAR(sum, 1.0, 1e-6) << n << " passes";
    EXPECT_EQ(std::max_element(kappa.begin(), kappa.end()), kappa.begin()) << "the strongest pass first";
    const double M = 4.0 / 3.0 * n * n;
    auto p = [&](double mu) {
      double prod = 1;
      for (float k : kappa) prod *= 1.0 - k * mu;
      return prod;
    };
    double lo = 1, hi = -1;
    for (int i = 0; i <= 4000; ++i) {
      const double v = p(M * i / 4000.0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_GE(lo, -1.0 / 3.0 - 1e-5) << n << " passes";
    EXPECT_LE(hi, 1.0 + 1e-5) << n << " passes";  // p(0) = 1, and p(M) = 1 for even n
    // Beyond M, T_n leaves [−1, 1]: p goes above 1 (n even) or below −1/3 (n odd).
    const double beyond = p(1.05 * M);
    EXPECT_TRUE(beyond > 1.0 || beyond < -1.0 / 3.0) << n << " passes: p(1.05 M) = " << beyond << " is still stable";
  }
}
