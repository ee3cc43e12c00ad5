// Surface tension of a given σ (issue 16) as checks over any backend, against
// Rayleigh 1879: a weightless drop of radius R given a small l = 2 deformation
// oscillates at ω² = 8σ/(ρR³), whatever the particle spacing; a cube of liquid
// pulls itself round without losing a particle. sim_surface_tension_test runs
// them on the CPU, cuda_sim_test on the GPU.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sim/simulation.hpp"
#include "sim/tests/validation.hpp"

namespace arfluid::sim::surface_tension_checks {

using Eigen::Vector3f;

inline constexpr double kPi = 3.14159265358979323846;

// A weightless sphere of water of radius R at spacing s, far from the walls.
inline SceneDesc weightless_drop(float R, float s) {
  SceneDesc sc;
  sc.particle_spacing = s;
  sc.gravity = Vector3f::Zero();
  sc.rate = 480;  // the deformation sampled every 2.1 ms
  sc.container = {Vector3f::Constant(-4 * R), Vector3f::Constant(4 * R)};
  sc.drops = {Drop{Vector3f::Zero(), Vector3f::Constant(R)}};
  return sc;
}

// D = (⟨z²⟩ − (⟨x²⟩ + ⟨y²⟩)/2) / ⟨r²⟩ about the centroid: the l = 2 (m = 0) deformation.
inline double deformation(const Simulation& sim) {
  const Vector3f c = validation::centroid(sim);
  double mx = 0, my = 0, mz = 0;
  for (const Vector3f& x : sim.positions()) {
    const Eigen::Vector3d d = (x - c).cast<double>();
    mx += d.x() * d.x(), my += d.y() * d.y(), mz += d.z() * d.z();
  }
  return (mz - 0.5 * (mx + my)) / (mx + my + mz);
}

struct Fit {
  double omega = 0, damping = 0, unexplained = 1;  // 1/s, 1/s, residual over variance
};

// Least squares of D0 + e^{−γt}(a cos ωt + b sin ωt): linear in (D0, a, b), searched over (ω, γ).
inline Fit fit_damped_oscillation(const std::vector<double>& t, const std::vector<double>& D) {
  double mean = 0, var = 0;
  for (double d : D) mean += d;
  mean /= static_cast<double>(D.size());
  for (double d : D) var += (d - mean) * (d - mean);
  Fit best;
  double best_r = INFINITY;
  Eigen::MatrixXd M(t.size(), 3);
  const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(D.data(), static_cast<Eigen::Index>(D.size()));
  for (double w = 2.0; w < 300.0; w *= 1.005) {
    for (double g = 0.0; g < 40.0; g += 1.0) {
      for (size_t k = 0; k < t.size(); ++k) {
        const double e = std::exp(-g * t[k]);
        M(static_cast<Eigen::Index>(k), 0) = 1.0;
        M(static_cast<Eigen::Index>(k), 1) = e * std::cos(w * t[k]);
        M(static_cast<Eigen::Index>(k), 2) = e * std::sin(w * t[k]);
      }
      const Eigen::Vector3d sol = (M.transpose() * M).ldlt().solve(M.transpose() * y);
      const double r = (M * sol - y).squaredNorm();
      if (r < best_r) best_r = r, best = {w, g, r / var};
    }
  }
  return best;
}

// The drop rests 0.3 s (it was cut from the lattice), is given the l = 2
// velocity field v = A (−x, −y, 2z) about its centroid, and its deformation is
// followed for 0.8 s (two Rayleigh periods at R = 1.5 cm, three at 1 cm).
inline void expect_rayleigh_period(float R, float s, const BackendFactory& backend = {}) {
  Simulation sim(weightless_drop(R, s), "drop", backend);
  const SimParameters& p = sim.parameters();
  const double rayleigh = 2 * kPi / std::sqrt(8.0 * p.surface_tension / (p.mass_density * R * R * R));
  for (int k = 0; k < 0.3 * 480; ++k) ASSERT_TRUE(sim.step());
  const float A = 0.7f;  // 1/s: D reaches about 0.05
  const Vector3f c = validation::centroid(sim);
  sim.add_velocity([&](const Vector3f& x) { return Vector3f(A * Vector3f(-(x - c).x(), -(x - c).y(), 2 * (x - c).z())); });
  std::vector<double> t, D;
  for (int k = 0; k <= 0.8 * 480; ++k) {
    if (k > 0) {
      ASSERT_TRUE(sim.step());
    }
    t.push_back(k / 480.0);
    D.push_back(deformation(sim));
  }
  const Fit fit = fit_damped_oscillation(t, D);
  const double period = 2 * kPi / std::sqrt(fit.omega * fit.omega + fit.damping * fit.damping);
  std::printf("drop R %.1f cm at s %.2f mm (%zu particles): l=2 period %.4f s (damping %.1f/s, unexplained %.3f), Rayleigh %.4f s, ratio %.3f\n",
              100 * R, 1000 * s, sim.particle_count(), period, fit.damping, fit.unexplained, rayleigh, period / rayleigh);
  ::testing::Test::RecordProperty("period_over_rayleigh", std::to_string(period / rayleigh));
  EXPECT_LT(fit.unexplained, 0.2) << "the deformation is not a damped oscillation";
  EXPECT_NEAR(period / rayleigh, 1.0, 0.2) << "R " << R << " s " << s;
}


// A 1 cm cube of water (1 000 particles at 1 mm) in zero gravity pulls itself
// round (its capillary time √(ρL³/σ) is 0.12 s) and stays one body. Water
// barely damps the l = 2 oscillation this sets off (Rayleigh's period is
// 0.16 s at this volume), so the shape is judged by the second-moment tensor
// averaged over 0.25–0.5 s (the shape it oscillates about) and by its corners.
inline void cube_relaxes_to_a_sphere_losing_no_particle(const BackendFactory& backend = {}) {
  SceneDesc sc;
  sc.particle_spacing = 0.001f;
  sc.gravity = Vector3f::Zero();
  sc.container = {Vector3f::Constant(-0.03f), Vector3f::Constant(0.03f)};
  sc.blocks = {{Vector3f::Constant(-0.005f), Vector3f::Constant(0.005f)}};
  Simulation sim(sc, "cube", backend);
  const double corners_before = validation::corner_ratio(sim);
  Eigen::Matrix3d mean_moment = Eigen::Matrix3d::Zero();
  for (int step = 1; step <= 60; ++step) {
    ASSERT_TRUE(sim.step());
    if (step <= 30) continue;
    const Vector3f c = validation::centroid(sim);
    for (const Vector3f& x : sim.positions()) mean_moment += (x - c).cast<double>() * (x - c).cast<double>().transpose();
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(mean_moment).eigenvalues();
  const double mean_ratio = std::sqrt(ev.maxCoeff() / ev.minCoeff());
  const Vector3f c = validation::centroid(sim);
  const double r_eq = std::cbrt(3.0 * sim.particle_count() / (4.0 * kPi)) * sc.particle_spacing;
  size_t strays = 0;
  for (const Vector3f& x : sim.positions()) strays += (x - c).norm() > 1.5 * r_eq;
  std::printf("cube: gyration ratio %.3f now, %.3f of the mean moments over 0.25-0.5 s; corners %.3f -> %.3f; %zu of %zu particles beyond 1.5 R\n",
              validation::gyration_ratio(sim), mean_ratio, corners_before, validation::corner_ratio(sim), strays, sim.particle_count());
  EXPECT_EQ(strays, 0u) << "particles left the drop";
  EXPECT_LT(mean_ratio, 1.05) << "the shape it oscillates about is not round";
  EXPECT_LT(validation::corner_ratio(sim), 1.1) << "corners " << corners_before << " -> " << validation::corner_ratio(sim);
}

// Issue 16's "drop on a solid": a drop of water 1.5 cm across (R = 0.75 cm)
// falls 3 cm (0.77 m/s at impact) onto a 6 × 6 cm box, 4 cm high, in a
// 16 cm tank; contact angle the default 70°. After 1.5 s it must be one body
// (≥ 95 % of the particles in the largest cluster of pairs closer than 1.5 s),
// at rest on the box (that cluster's rms speed under 1 cm/s and ≥ 95 % of all
// particles on the box's top), and no wider than twice its diameter (the
// cluster's largest horizontal extent, plus s). Real water rests there as a
// puddle 2 l_c sin(θ/2) = 3.1 mm high (l_c = √(σ/ρg) = 2.7 mm), 2.7 cm
// across: 1.79 × 2R. expect_drop_on_a_box_alike compares two spacings.
struct DropOnABox {
  size_t particles = 0;
  double cluster = 0, on_box = 0, rms_speed = 0, width = 0;  // shares of all particles, m/s, m
};

inline DropOnABox drop_on_a_box(float s, const BackendFactory& backend = {}) {
  const float R = 0.0075f, fall = 0.03f, half = 0.03f, top = 0.04f;
  SceneDesc sc;
  sc.particle_spacing = s;
  sc.rate = 240;
  sc.container = {Vector3f(-0.08f, -0.08f, 0.0f), Vector3f(0.08f, 0.08f, 0.16f)};
  SolidDesc box;
  box.type = SolidType::box;
  box.half_extents = Vector3f(half, half, top / 2);
  box.position = Vector3f(0, 0, top / 2);
  sc.solids = {box};
  sc.drops = {Drop{Vector3f(0, 0, top + fall + R), Vector3f::Constant(R)}};
  Simulation sim(sc, "drop on a box", backend);
  for (int k = 0; k < 1.5 * 240; ++k) {
    if (!sim.step()) {
      ADD_FAILURE() << "step failed";
      return {};
    }
  }
  const std::span<const Vector3f> x = sim.positions(), v = sim.velocities();
  const size_t n = x.size();
  // Largest cluster: union-find over pairs closer than 1.5 s.
  std::vector<size_t> parent(n);
  for (size_t i = 0; i < n; ++i) parent[i] = i;
  auto root = [&](size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  const float link2 = 2.25f * s * s;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      if ((x[i] - x[j]).squaredNorm() < link2) parent[root(i)] = root(j);
    }
  }
  std::vector<size_t> size(n, 0);
  for (size_t i = 0; i < n; ++i) ++size[root(i)];
  const size_t big = static_cast<size_t>(std::max_element(size.begin(), size.end()) - size.begin());
  DropOnABox r;
  r.particles = n;
  double width2 = 0, speed2 = 0;
  size_t members = 0, on_box = 0;
  for (size_t i = 0; i < n; ++i) {
    on_box += std::abs(x[i].x()) < half + s && std::abs(x[i].y()) < half + s && x[i].z() > top - s;
    if (root(i) != big) continue;
    ++members;
    speed2 += v[i].squaredNorm();
    for (size_t j = 0; j < n; ++j) {
      if (root(j) == big) width2 = std::max(width2, static_cast<double>((x[i] - x[j]).head<2>().squaredNorm()));
    }
  }
  r.cluster = static_cast<double>(members) / n;
  r.on_box = static_cast<double>(on_box) / n;
  r.rms_speed = std::sqrt(speed2 / members);
  r.width = std::sqrt(width2) + s;
  std::printf("drop on a box at s %.2f mm (%zu particles): largest cluster %.1f %%, on the box %.1f %%, rms speed %.4f m/s, width %.1f mm = %.2f x 2R\n",
              1000 * s, n, 100 * r.cluster, 100 * r.on_box, r.rms_speed, 1000 * r.width, r.width / (2 * R));
  EXPECT_GE(r.cluster, 0.95) << "not one body at s " << s;
  EXPECT_GE(r.on_box, 0.95) << "not on the box at s " << s;
  EXPECT_LT(r.rms_speed, 0.01) << "not at rest at s " << s;
  EXPECT_LE(r.width, 2 * (2 * R)) << "wider than twice its diameter at s " << s;
  return r;
}

// The same drop at spacings s and 2 s: each passes, and their widths agree within 20 %.
inline void expect_drop_on_a_box_alike(float s, const BackendFactory& backend = {}) {
  const DropOnABox fine = drop_on_a_box(s, backend), coarse = drop_on_a_box(2 * s, backend);
  ::testing::Test::RecordProperty("width_ratio", std::to_string(coarse.width / fine.width));
  EXPECT_NEAR(coarse.width / fine.width, 1.0, 0.2) << "widths " << fine.width << " and " << coarse.width;
}

}  // namespace arfluid::sim::surface_tension_checks
