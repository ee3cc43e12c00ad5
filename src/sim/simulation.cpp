// The substep loop and scene stepping of Simulation (see simulation.hpp).
#include "sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/errors.hpp"
#include "sim/surface_tension.hpp"
#include "sim/contacts.hpp"
#include "sim/cpu_backend.hpp"
#include "sim/solid_path.hpp"

namespace arfluid::sim {

namespace {

using Eigen::Vector3f;

// More particles than this is a spacing typo, not a scene.
constexpr double kMaxParticles = 5e7;

// A solid moves at most this fraction of h per substep, so a fast tool cannot
// jump over a particle between two contact passes.
constexpr float kSolidTravelOverH = 0.5f;

Solid make_solid(const SolidDesc& d, const Eigen::Isometry3f& T_world_solid) {
  Solid s;
  s.type = d.type;
  s.radius = d.radius;
  s.half_extents = d.half_extents;
  s.half_length = d.half_length;
  s.adhesion = csf::adhesion_of_contact_angle(d.contact_angle.value_or(kDefaultContactAngle));
  s.R_world_solid = T_world_solid.linear();
  s.t_world_solid = T_world_solid.translation();
  return s;
}

}  // namespace

std::vector<float> relaxation_weights(int passes) {
  // p(μ) = Π_m (1 − κ_m μ) = 1/3 + (2/3) T_n(1 − 2μ/M) with M = (4/3) n²:
  // p(0) = 1, p′(0) = −Σ κ_m = −1, and |T_n| ≤ 1 keeps p in [−1/3, 1] on
  // [0, M]. Its roots are where T_n = −1/2, at n·acos(x) = 2π/3 + 2πj or
  // 4π/3 + 2πj, and κ_m = 1/μ_m; the strongest pass comes first.
  std::vector<float> k;
  const double M = 4.0 / 3.0 * passes * passes, pi = 3.14159265358979323846;
  for (int m = 0; m < passes; ++m) {
    const double theta = ((m % 2 == 0) ? 2.0 * pi / 3.0 : 4.0 * pi / 3.0) + 2.0 * pi * (m / 2);
    const double x = std::cos(theta / passes);
    k.push_back(static_cast<float>(1.0 / (0.5 * M * (1.0 - x))));
  }
  return k;
}

float substep_limit(const SimParameters& p, float particle_speed) {
  // The motion: no particle moves more than cfl·h in a substep, at its speed
  // now plus what gravity adds over the substep (v Δt + ½ g Δt² = cfl·h).
  const float g = p.gravity.norm();
  const float reach = p.cfl * p.h;
  const float v = particle_speed;
  // (The root of ½ g Δt² + v Δt = reach, written without cancellation.)
  const float dt_motion = 2.0f * reach / (v + std::sqrt(v * v + 2.0f * g * reach) + 1e-12f);
  // The relaxation: Δt² k enters each substep; it is stable while c Δt ≤ relaxation_cfl·h,
  // and n Chebyshev-weighted passes hold the same over n times the step.
  float dt = std::min(dt_motion, static_cast<float>(p.relaxation_passes) * p.relaxation_cfl * p.h / p.sound_speed);
  // Capillary waves of the shortest wavelength the particles carry (Brackbill,
  // Kothe & Zemach 1992): Δt ≤ capillary_cfl √(ρ_m s³ / (2π σ)); at 0.5 a
  // weightless 1 cm cube of water at 1 mm threw particles out after 1.4 s.
  if (p.surface_tension > 0) {
    dt = std::min(dt, p.capillary_cfl * std::sqrt(p.mass_density * p.spacing * p.spacing * p.spacing / (6.2831853f * p.surface_tension)));
  }
  // Springs likewise (Δt² k_s), their wave speed h √(10 k_s) in the place of c.
  if (p.springs && p.spring_stiffness > 0) dt = std::min(dt, p.relaxation_cfl / std::sqrt(10.0f * p.spring_stiffness));
  return dt;
}

Simulation::Simulation(const SceneDesc& scene, const std::string& source, const BackendFactory& backend)
    : scene_(scene) {
  validate(scene_, source);
  params_ = derive_parameters(scene_);
  relaxation_weights_ = relaxation_weights(params_.relaxation_passes);
  wall_weight_ = WallWeight(params_.spacing, params_.h);
  for (const SolidDesc& d : scene_.solids) {
    const Eigen::Isometry3f T = pose_at(d, 0.0);
    solids_.push_back(make_solid(d, T));
    pose_start_.push_back(T);
    pose_end_.push_back(T);
  }
  given_velocity_.resize(solids_.size());
  fill_blocks(source);
  const SolverSetup setup{state_, params_, scene_.container, wall_weight_, solids_};
  backend_ = backend ? backend(setup) : make_cpu_backend(setup);
  host_stale_ = true;  // the backend sorted the particles and computed their densities
}

const FluidState& Simulation::state() const {
  if (host_stale_) {
    backend_->download(state_);
    host_stale_ = false;
  }
  return state_;
}

void Simulation::add_velocity(const std::function<Vector3f(const Vector3f&)>& dv) {
  state();  // the host copy up to date
  for (size_t i = 0; i < state_.size(); ++i) state_.v[i] += dv(state_.x[i]);
  backend_->upload_velocities(state_);
}

void Simulation::fill_blocks(const std::string& source) {
  const float s = params_.spacing;
  double estimate = 0;
  for (const Aabb& b : scene_.blocks) estimate += ((b.max - b.min) / s).array().ceil().cast<double>().prod();
  for (const Drop& d : scene_.drops) estimate += (2.0f * d.radii / s).array().ceil().cast<double>().prod();
  if (estimate > kMaxParticles) {
    throw InputError(source, "particle_spacing: the blocks would hold about " + std::to_string(static_cast<long long>(estimate)) +
                                 " particles (more than 50 000 000)");
  }
  std::vector<Vector3f> points;
  // A lattice point may hold fluid: inside the container, not within half a spacing of a solid.
  auto open_to_fluid = [&](const Vector3f& p) {
    if ((p.array() < scene_.container.min.array()).any() || (p.array() > scene_.container.max.array()).any()) return false;
    for (const Solid& solid : solids_)
      if (solid.sample(p).distance < 0.5f * s) return false;
    return true;
  };
  for (size_t bi = 0; bi < scene_.blocks.size(); ++bi) {
    const Aabb& b = scene_.blocks[bi];
    Eigen::Vector3i n;
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::floor((b.max[a] - b.min[a]) / s + 1e-3f)));
    for (int k = 0; k < n.z(); ++k) {
      for (int j = 0; j < n.y(); ++j) {
        for (int i = 0; i < n.x(); ++i) {
          const Vector3f p = b.min + s * Vector3f(i + 0.5f, j + 0.5f, k + 0.5f);
          if (!open_to_fluid(p)) continue;
          bool skip = false;
          for (size_t e = 0; e < bi && !skip; ++e) {
            const Aabb& o = scene_.blocks[e];
            skip = (p.array() > o.min.array()).all() && (p.array() < o.max.array()).all();
          }
          if (!skip) points.push_back(p);
        }
      }
    }
  }
  // Drops: the lattice points inside each ellipsoid (the lattice of the
  // drop's own bounding box), leaving out what the blocks and earlier drops hold.
  for (size_t di = 0; di < scene_.drops.size(); ++di) {
    const Drop& d = scene_.drops[di];
    const Vector3f lo = d.centre - d.radii;
    Eigen::Vector3i n;
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::floor(2.0f * d.radii[a] / s + 1e-3f)));
    const Vector3f offset = 0.5f * (2.0f * d.radii - s * n.cast<float>());  // centre the lattice on the drop
    auto inside = [](const Drop& e, const Vector3f& p) { return ((p - e.centre).array() / e.radii.array()).matrix().squaredNorm() <= 1.0f; };
    for (int k = 0; k < n.z(); ++k) {
      for (int j = 0; j < n.y(); ++j) {
        for (int i = 0; i < n.x(); ++i) {
          const Vector3f p = lo + offset + s * Vector3f(i + 0.5f, j + 0.5f, k + 0.5f);
          if (!inside(d, p)) continue;
          if (!open_to_fluid(p)) continue;
          bool skip = false;
          for (const Aabb& o : scene_.blocks) skip = skip || ((p.array() > o.min.array()).all() && (p.array() < o.max.array()).all());
          for (size_t e = 0; e < di && !skip; ++e) skip = inside(scene_.drops[e], p);
          if (!skip) points.push_back(p);
        }
      }
    }
  }
  if (points.empty()) {
    throw InputError(source, "blocks: the scene has no fluid (every lattice point is inside a solid or outside the container)");
  }
  state_.resize(points.size(), params_.springs);
  for (size_t i = 0; i < points.size(); ++i) {
    state_.x[i] = points[i];
    state_.v[i] = Vector3f::Zero();
    state_.id[i] = static_cast<uint32_t>(i);
    state_.index_of_id[i] = static_cast<uint32_t>(i);
  }
}

Eigen::Isometry3f Simulation::tool_offset(size_t i) const {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = scene_.solids[i].rotation.toRotationMatrix();
  T.translation() = scene_.solids[i].position;
  return T;
}

void Simulation::set_solid_pose(size_t i, const Eigen::Isometry3f& T_world_solid) {
  pose_end_.at(i) = T_world_solid;
  given_velocity_[i].reset();
}

void Simulation::set_solid_motion(size_t i, const Eigen::Isometry3f& T_world_solid, const Vector3f& linear_velocity,
                                  const Vector3f& angular_velocity) {
  pose_end_.at(i) = T_world_solid;
  given_velocity_[i] = std::make_pair(linear_velocity, angular_velocity);
}

void Simulation::place_solid(size_t i, const Eigen::Isometry3f& T_world_solid) {
  pose_start_.at(i) = pose_end_.at(i) = T_world_solid;
  given_velocity_[i].reset();
  solids_[i].R_world_solid = T_world_solid.linear();
  solids_[i].t_world_solid = T_world_solid.translation();
  solids_[i].linear_velocity.setZero();
  solids_[i].angular_velocity.setZero();
}

void Simulation::drive_solids_by_path() {
  const double t_end = static_cast<double>(step_index_ + 1) / params_.rate;
  for (size_t i = 0; i < solids_.size(); ++i) pose_end_[i] = pose_at(scene_.solids[i], t_end);
}

float Simulation::max_speed() const {
  const FluidState& s = state();
  const int n = static_cast<int>(s.size());
  float vmax2 = 0;
#pragma omp parallel for schedule(static) reduction(max : vmax2)
  for (int i = 0; i < n; ++i) vmax2 = std::max(vmax2, s.v[i].squaredNorm());
  return std::sqrt(vmax2);
}

uint64_t Simulation::penetrations() const {
  return CountPenetrations(state(), Boundaries{scene_.container, solids_, &wall_weight_});
}

void Simulation::substep(float dt) {
  SolverBackend& b = *backend_;
  b.begin_substep(solids_);
  b.run([&] {
    b.viscosity_and_predict(dt);
    if (params_.springs) b.springs(dt);
    // Double density relaxation in relaxation_passes (≥ 1) passes of
    // strengths κ_m Δt² (Σ κ_m = 1; Chebyshev's weights, README "Time step"):
    // pass m is the relaxation of a substep of √κ_m Δt; the last comes with
    // the velocities and contacts (one pass over the particles on the GPU).
    const size_t passes = relaxation_weights_.size();
    for (size_t m = 0; m < passes; ++m) {
      b.densities();
      const float relaxation_dt = std::sqrt(relaxation_weights_[m]) * dt;
      if (m + 1 < passes) {
        b.relaxation_displacements(relaxation_dt);
      } else {
        b.relaxation_and_contacts(relaxation_dt, dt);
      }
    }
  });
  host_stale_ = true;
}

bool Simulation::step() {
  if (nan_) return false;
  const float dt_scene = static_cast<float>(1.0 / params_.rate);
  const float dt_cfl = substep_limit(params_, max_speed_);
  float travel = 0;  // farthest any solid's surface moves over the step
  for (size_t i = 0; i < solids_.size(); ++i) {
    const Eigen::AngleAxisf turn(Eigen::Matrix3f(pose_end_[i].linear() * pose_start_[i].linear().transpose()));
    travel = std::max(travel, (pose_end_[i].translation() - pose_start_[i].translation()).norm() +
                                  std::abs(turn.angle()) * solids_[i].bounding_radius());
  }
  const int wanted = std::max({1, static_cast<int>(std::ceil(dt_scene / dt_cfl - 1e-4f)),
                               static_cast<int>(std::ceil(travel / (kSolidTravelOverH * params_.h)))});
  const int substeps = std::min(wanted, params_.max_substeps);
  const float dt = dt_scene / static_cast<float>(substeps);
  backend_->begin_step();

  // The solids' motion over this step: velocities of the rigid motion start -> end.
  std::vector<Vector3f> linear(solids_.size()), angular(solids_.size());
  for (size_t i = 0; i < solids_.size(); ++i) {
    if (given_velocity_[i]) {
      linear[i] = given_velocity_[i]->first;
      angular[i] = given_velocity_[i]->second;
      continue;
    }
    linear[i] = (pose_end_[i].translation() - pose_start_[i].translation()) / dt_scene;
    const Eigen::AngleAxisf turn(Eigen::Matrix3f(pose_end_[i].linear() * pose_start_[i].linear().transpose()));
    angular[i] = turn.axis() * (turn.angle() / dt_scene);
  }
  for (int k = 1; k <= substeps; ++k) {
    const float w = static_cast<float>(k) / static_cast<float>(substeps);
    for (size_t i = 0; i < solids_.size(); ++i) {
      const Eigen::Quaternionf q0(pose_start_[i].linear()), q1(pose_end_[i].linear());
      solids_[i].R_world_solid = q0.slerp(w, q1).toRotationMatrix();
      solids_[i].t_world_solid = pose_start_[i].translation() + w * (pose_end_[i].translation() - pose_start_[i].translation());
      solids_[i].linear_velocity = linear[i];
      solids_[i].angular_velocity = angular[i];
    }
    substep(dt);
    if (backend_->failed_mid_step()) break;
  }
  const StepTotals totals = backend_->end_step();
  if (totals.first_bad_id != std::numeric_limits<uint32_t>::max()) {
    nan_ = NanReport{step_index_ + 1, totals.first_bad_id};
    return false;
  }
  max_speed_ = std::sqrt(totals.speed2);
  pose_start_ = pose_end_;
  for (auto& g : given_velocity_) g.reset();
  ++step_index_;
  last_.substeps = substeps;
  last_.cfl_limited = wanted > substeps;
  last_.max_speed = max_speed_;
  last_.contacts = totals.contacts;
  last_.penetrations = totals.penetrations;
  last_.neighbour_overflow = totals.neighbour_overflow;
  return true;
}

}  // namespace arfluid::sim
