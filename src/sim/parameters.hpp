// The liquid's physical parameters, every one resolved: scene overrides where
// given, otherwise derived from `particle_spacing` s (defaults in README.md):
//   h      = 2 s                                  interaction radius
//   ρ0     = Σ_lattice (1 − r/h)²                 interior of the initial lattice
//   v_ref  = max(√(2 g H), fastest scripted solid) H: fluid height
//   c      = 7 v_ref                              numerical sound speed (≈1% compression)
//   k      = 6 c² / (ρ0 Σ_lattice (1 − r/h) r)    from linearising the relaxation
//   k_near = 0.1 k,  σ = 0.2 c/h,  β = 0.5/h
// and the substep from the CFL limit Δt ≤ cfl · h / (c + |v|max).
#pragma once

#include <Eigen/Core>

#include "sim/scene.hpp"

namespace arfluid::sim {

struct SimParameters {
  float spacing = 0;
  float h = 0;
  float rest_density = 0;
  float rest_near_density = 0;  // of the interior lattice, for reference
  float stiffness = 0;
  float near_stiffness = 0;
  float viscosity_linear = 0;
  float viscosity_quadratic = 0;
  bool springs = false;
  float spring_stiffness = 0;
  float plasticity = 0;
  float yield_ratio = 0;
  float friction = 0;
  float restitution = 0;
  float max_speed = 0;
  float cfl = 0;
  int max_substeps = 0;
  float sound_speed = 0;
  float reference_speed = 0;
  Eigen::Vector3f gravity = Eigen::Vector3f::Zero();
  double rate = 0;
};

SimParameters derive_parameters(const SceneDesc& scene);

}  // namespace arfluid::sim
