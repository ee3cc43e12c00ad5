// One liquid in one scene, stepped at the scene's fixed rate on a backend
// (solver_backend.hpp: the CPU's OpenMP passes, or CUDA kernels).
//
// A scene step of 1/rate seconds is split into equal substeps, no longer than
// `substep_limit` (the motion: no particle moves more than cfl·h in one; the
// relaxation's and springs' stability: c·Δt ≤ relaxation_cfl·h), and enough
// that no solid moves more than kSolidTravelOverH·h in one; at most
// max_substeps. Each substep is Clavet 2005 Alg. 1 in gather form:
// neighbour grid and lists, gravity + viscosity impulses, prediction, springs,
// double density relaxation with Harada wall weights, velocity from
// displacement (capped), contact projection, NaN check.
//
// Solids move by the interface the live pipeline uses: before `step()` the
// caller sets each solid's pose for the END of the step (`set_solid_pose`,
// T_world_solid; for attach: tool that is T_world_tool * tool_offset(i));
// substeps interpolate from the previous pose and give the solid the velocity
// of that motion. Headless runs call `drive_solids_by_path()` instead, which
// samples the solids' `path` keyframes (or holds their pose when they have none).
//
// This is the one step sequence of every backend: the substep count, the
// solids' motion, the order of the passes and the statistics are decided here;
// the backend runs the passes and keeps its own neighbour search. The particle
// arrays read through the accessors below are the host copy, brought up to
// date from the backend when read (a GPU copies its particles back then).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "sim/fluid_state.hpp"
#include "sim/parameters.hpp"
#include "sim/scene.hpp"
#include "sim/solid.hpp"
#include "sim/solver_backend.hpp"
#include "sim/wall_weight.hpp"

namespace arfluid::sim {

struct StepStats {
  int substeps = 0;
  float max_speed = 0;             // largest particle speed at the end of the step (m/s)
  uint64_t contacts = 0;           // particle projections, summed over substeps
  uint64_t penetrations = 0;       // particles left inside a solid or outside the container, summed over substeps
  uint64_t neighbour_overflow = 0; // neighbours beyond kMaxNeighbours, dropped
  bool cfl_limited = false;        // max_substeps was too few for substep_limit
};

struct NanReport {
  uint64_t step = 0;         // the scene step that produced it (1-based: step 1 goes from t=0 to 1/rate)
  uint32_t particle_id = 0;  // lowest id with a non-finite position or velocity
};

// The longest substep for particles whose top speed is `particle_speed` (m/s):
// the least of cfl·h of travel (speed plus gravity's gain over the substep),
// relaxation_cfl·h / c, and with springs relaxation_cfl / √(10 k_s) (README).
float substep_limit(const SimParameters& p, float particle_speed);

// The strengths κ_m (fractions of Δt² k, summing to 1) of n relaxation passes
// in one substep, whose product Π (1 − κ_m μ) stays in (−1/3, 1] for μ up to
// n² times one pass's limit (README, "Time step").
std::vector<float> relaxation_weights(int passes);

class Simulation {
 public:
  // Fills the scene's blocks with particles on a lattice of `particle_spacing`
  // (cell centres, leaving out points inside a solid, outside the container or
  // inside an earlier block). Throws InputError(source, ...) for an invalid
  // scene or one whose blocks hold no particle. `backend` makes the backend
  // the passes run on (make_cpu_backend when empty).
  Simulation(const SceneDesc& scene, const std::string& source, const BackendFactory& backend = {});
  // The backend keeps references into the simulation: it stays where it was made.
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const SceneDesc& scene() const { return scene_; }
  const SimParameters& parameters() const { return params_; }
  size_t particle_count() const { return state_.size(); }
  // Particle arrays in their current (cell-sorted) order; ids()[i] is particle i's stable id.
  std::span<const Eigen::Vector3f> positions() const { return state().x; }
  std::span<const Eigen::Vector3f> velocities() const { return state().v; }
  std::span<const uint32_t> ids() const { return state().id; }
  uint32_t index_of_id(uint32_t id) const { return state().index_of_id[id]; }
  std::span<const float> densities() const { return state().density; }  // from the last relaxation
  // The host copy of the particles, up to date. Of the backend's scratch arrays
  // only the CPU's are meaningful here.
  const FluidState& state() const;
  // Adds dv(x) to every particle's velocity (experiments and tests: a kick of
  // a given flow field). Backends that keep the particles elsewhere may refuse
  // (SolverBackend::upload_velocities).
  void add_velocity(const std::function<Eigen::Vector3f(const Eigen::Vector3f&)>& dv);
  // The backend the passes run on.
  const SolverBackend& backend() const { return *backend_; }
  // Everything the backend was given has finished (for timing).
  void wait() { backend_->wait(); }

  size_t solid_count() const { return solids_.size(); }
  const Solid& solid(size_t i) const { return solids_[i]; }
  // T_tool_solid of a solid attached to the tool (its position/rotation keys).
  Eigen::Isometry3f tool_offset(size_t i) const;
  // Pose of solid i at the end of the next step(); its velocity over the step
  // is that of the motion from where it is now.
  void set_solid_pose(size_t i, const Eigen::Isometry3f& T_world_solid);
  // The same, with the velocities the contacts give the liquid taken from the
  // caller (the tracking filter's, world frame) instead of the pose difference.
  void set_solid_motion(size_t i, const Eigen::Isometry3f& T_world_solid, const Eigen::Vector3f& linear_velocity,
                        const Eigen::Vector3f& angular_velocity);
  // Puts solid i at a pose now, without sweeping through the space between
  // (a tool taken out of the scene or put back); it is at rest there.
  void place_solid(size_t i, const Eigen::Isometry3f& T_world_solid);
  // T_world_solid of solid i now (at the end of the last step).
  Eigen::Isometry3f solid_pose(size_t i) const { return pose_start_.at(i); }
  // Headless runs: every solid to its path pose (or held pose) at the end of the next step.
  void drive_solids_by_path();

  // One scene step of 1/rate. Returns false, leaving the state as it was found
  // bad, when a NaN/inf appeared (see nan()); later calls do nothing.
  bool step();
  // One substep of dt with the solids where they are (benchmarks step this).
  void substep(float dt);

  uint64_t step_index() const { return step_index_; }
  double time_s() const { return static_cast<double>(step_index_) / params_.rate; }
  const StepStats& last_step() const { return last_; }
  // Neighbour-list builds since construction (CPU: Verlet lists, not every
  // substep), and the lists' skin: they hold the pairs within h + skin at
  // state().x_build.
  uint64_t list_builds() const { return backend_->list_builds(); }
  float list_skin() const { return backend_->list_skin(); }
  // Called before each pair pass (solver_backend.hpp); the CPU backend only. Empty: no call.
  void set_pair_pass_observer(PairPassObserver f) { backend_->set_pair_pass_observer(std::move(f)); }
  const std::optional<NanReport>& nan() const { return nan_; }
  // Particles inside a solid or outside the container now.
  uint64_t penetrations() const;
  float max_speed() const;

 private:
  void fill_blocks(const std::string& source);

  SceneDesc scene_;
  SimParameters params_;
  std::vector<float> relaxation_weights_;  // κ_m of the substep's relaxation passes
  WallWeight wall_weight_;
  // The host copy; mutable because reading it through a const accessor first
  // brings it up to date from the backend.
  mutable FluidState state_;
  mutable bool host_stale_ = false;  // the backend has moved the particles since the last download
  std::vector<Solid> solids_;
  std::unique_ptr<SolverBackend> backend_;
  std::vector<Eigen::Isometry3f> pose_start_, pose_end_;
  // Per solid: the velocities given with pose_end_ (set_solid_motion), else empty.
  std::vector<std::optional<std::pair<Eigen::Vector3f, Eigen::Vector3f>>> given_velocity_;
  uint64_t step_index_ = 0;
  StepStats last_;
  float max_speed_ = 0;  // at the end of the last step
  std::optional<NanReport> nan_;
};

}  // namespace arfluid::sim
