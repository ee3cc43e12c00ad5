// The substep loop and scene stepping of Simulation (see simulation.hpp).
#include "sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/errors.hpp"
#include "sim/solid_path.hpp"

namespace arfluid::sim {

namespace {

using Eigen::Vector3f;

// More particles than this is a spacing typo, not a scene.
constexpr double kMaxParticles = 5e7;

// Verlet skin of the neighbour lists and margin of the close lists, relative to
// h (see substep()); chosen by instruction counts of the bench scene
// (profiling/sim.md): a wider skin rebuilds less often but lengthens the
// density pass, a wider margin lengthens the other pair passes.
constexpr float kSkinOverH = 0.2f;
constexpr float kCloseMarginOverH = 0.05f;
// A solid moves at most this fraction of h per substep, so a fast tool cannot
// jump over a particle between two contact passes.
constexpr float kSolidTravelOverH = 0.5f;

Solid make_solid(const SolidDesc& d, const Eigen::Isometry3f& T_world_solid) {
  Solid s;
  s.type = d.type;
  s.radius = d.radius;
  s.half_extents = d.half_extents;
  s.half_length = d.half_length;
  s.R_world_solid = T_world_solid.linear();
  s.t_world_solid = T_world_solid.translation();
  return s;
}

template <class T, int Stride>
void copy_slots(const std::vector<T>& from, size_t i, std::vector<T>& to, size_t k) {
  std::copy_n(&from[i * Stride], Stride, &to[k * Stride]);
}

}  // namespace

Simulation::Simulation(const SceneDesc& scene, const std::string& source) : scene_(scene) {
  validate(scene_, source);
  params_ = derive_parameters(scene_);
  wall_weight_ = WallWeight(params_.spacing, params_.h);
  for (const SolidDesc& d : scene_.solids) {
    const Eigen::Isometry3f T = pose_at(d, 0.0);
    solids_.push_back(make_solid(d, T));
    pose_start_.push_back(T);
    pose_end_.push_back(T);
  }
  given_velocity_.resize(solids_.size());
  fill_blocks(source);
  // The grid covers the container and a margin of cells around it.
  grid_lo_ = scene_.container.min - Vector3f::Constant(params_.h);
  grid_hi_ = scene_.container.max + Vector3f::Constant(params_.h);
  skin_ = kSkinOverH * params_.h;
  // Rebuilt once a particle may have moved skin/2 from where the lists were
  // built; 0.1 % less covers the rounding of the distances compared.
  drift_limit2_ = 0.25f * skin_ * skin_ * (1.0f - 1e-3f);
  close_margin_ = kCloseMarginOverH * params_.h;
  moved_limit2_ = 0.25f * close_margin_ * close_margin_ * (1.0f - 1e-3f);
  moved2_ = std::numeric_limits<float>::infinity();  // no close lists yet
  // Permutation scratch, sized here: sort_by_cell runs inside the parallel region.
  id_tmp_.resize(state_.size());
  cell_tmp_.resize(state_.size());
  prev_tmp_.resize(state_.size());
  if (params_.springs) {
    spring_partner_tmp_.resize(state_.spring_partner.size());
    spring_rest_tmp_.resize(state_.spring_rest.size());
    spring_count_tmp_.resize(state_.size());
  }
  // Lists, the packed copies and the densities of the initial lattice, so
  // densities() means something before the first step.
  totals_.reserve();
  Boundaries b{scene_.container, solids_, &wall_weight_};
  rebuild_lists(state_.packed_x);
  state_.packed_pred = state_.packed_x;
  ComputeDensities(state_, params_, b, close_margin_);
  list_builds_ = 0;
}

void Simulation::fill_blocks(const std::string& source) {
  const float s = params_.spacing;
  double estimate = 0;
  for (const Aabb& b : scene_.blocks) estimate += ((b.max - b.min) / s).array().ceil().cast<double>().prod();
  if (estimate > kMaxParticles) {
    throw InputError(source, "particle_spacing: the blocks would hold about " + std::to_string(static_cast<long long>(estimate)) +
                                 " particles (more than 50 000 000)");
  }
  std::vector<Vector3f> points;
  for (size_t bi = 0; bi < scene_.blocks.size(); ++bi) {
    const Aabb& b = scene_.blocks[bi];
    Eigen::Vector3i n;
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::floor((b.max[a] - b.min[a]) / s + 1e-3f)));
    for (int k = 0; k < n.z(); ++k) {
      for (int j = 0; j < n.y(); ++j) {
        for (int i = 0; i < n.x(); ++i) {
          const Vector3f p = b.min + s * Vector3f(i + 0.5f, j + 0.5f, k + 0.5f);
          if ((p.array() < scene_.container.min.array()).any() || (p.array() > scene_.container.max.array()).any()) continue;
          bool skip = false;
          for (const Solid& solid : solids_) skip = skip || solid.sample(p).distance < 0.5f * s;
          for (size_t e = 0; e < bi && !skip; ++e) {
            const Aabb& o = scene_.blocks[e];
            skip = (p.array() > o.min.array()).all() && (p.array() < o.max.array()).all();
          }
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

void Simulation::sort_by_cell(std::vector<float>& packed_positions) {
  FluidState& s = state_;
  const int n = static_cast<int>(s.size());
  // One loop for every permuted array. Iteration k reads sorted_ids[k] before it writes it.
  uint32_t* order = grid_.sorted_ids.data();
#pragma omp for schedule(static)
  for (int k = 0; k < n; ++k) {
    const uint32_t from = order[k];
    s.x_tmp[k] = s.x[from];
    s.v_tmp[k] = s.v[from];
    prev_tmp_[k] = s.x_prev[from];
    store_packed(packed_positions, static_cast<size_t>(k), s.x[from]);
    store_packed(s.packed_v, static_cast<size_t>(k), s.v[from]);
    id_tmp_[k] = s.id[from];
    cell_tmp_[k] = grid_.particle_cell[from];
    s.index_of_id[s.id[from]] = static_cast<uint32_t>(k);
    if (params_.springs) {
      copy_slots<uint32_t, kMaxSprings>(s.spring_partner, from, spring_partner_tmp_, k);
      copy_slots<float, kMaxSprings>(s.spring_rest, from, spring_rest_tmp_, k);
      spring_count_tmp_[k] = s.spring_count[from];
    }
    order[k] = static_cast<uint32_t>(k);
  }
#pragma omp single
  {
    s.x.swap(s.x_tmp);
    s.v.swap(s.v_tmp);
    s.x_prev.swap(prev_tmp_);
    s.id.swap(id_tmp_);
    grid_.particle_cell.swap(cell_tmp_);
    if (params_.springs) {
      s.spring_partner.swap(spring_partner_tmp_);
      s.spring_rest.swap(spring_rest_tmp_);
      s.spring_count.swap(spring_count_tmp_);
    }
  }
}

void Simulation::observe(PairPass pass, ListKind lists) {
  if (!observer_) return;
#pragma omp single
  observer_(pass, state_, lists);
}

void Simulation::rebuild_lists(std::vector<float>& packed_positions) {
  const float radius = params_.h + skin_;
#pragma omp single
  {
    // Cells of half the radius: the 5³ cells scanned cover less volume than 3³ cells of the radius.
    grid_.build(state_.x, 0.5f * radius, grid_lo_, grid_hi_);
    ++list_builds_;
  }
  sort_by_cell(packed_positions);
  BuildNeighbourLists(state_, grid_, radius, substep_overflow_);
  balance_shares();
}

void Simulation::balance_shares() {
  // A particle costs about 8 list entries' worth besides its list (walls, contacts).
#pragma omp single
  state_.shares.balance(state_.neighbour_count, static_cast<int>(state_.size()), team_size(), 8);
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
  const int n = static_cast<int>(state_.size());
  float vmax2 = 0;
#pragma omp parallel for schedule(static) reduction(max : vmax2)
  for (int i = 0; i < n; ++i) vmax2 = std::max(vmax2, state_.v[i].squaredNorm());
  return std::sqrt(vmax2);
}

uint64_t Simulation::penetrations() const {
  return CountPenetrations(state_, Boundaries{scene_.container, solids_, &wall_weight_});
}

void Simulation::substep(float dt) {
  // Two lists per particle (fluid_state.hpp). The Verlet lists: built at
  // positions x_build with the radius h + skin, and rebuilt before any pass
  // whose positions may lie skin/2 or more from x_build. Invariant: every pair
  // within h at the positions a pair pass evaluates is in the Verlet lists
  // (|x_i − x_j| < h and both within skin/2 of x_build give
  // |x_build,i − x_build,j| < h + skin). The viscosity pass reads the substep's
  // start positions (their drift is the previous contacts pass's max), springs
  // and relaxation the predicted ones (the prediction's max, and again after the
  // springs' displacement).
  // The close lists: the density pass keeps the Verlet entries within h + margin
  // at its positions x_pred; the displacement pass, at the same positions, reads
  // them, and so does the next viscosity pass while every particle is within
  // margin/2 of x_pred (the contacts pass's max), by the same argument.
  const Boundaries b{scene_.container, solids_, &wall_weight_};
  const bool stale = drift2_ > drift_limit2_;
  const ListKind viscosity_lists = !stale && moved2_ < moved_limit2_ ? ListKind::close : ListKind::verlet;
  totals_.reserve();
#pragma omp parallel
  {
    // Every thread tests before any may rebalance (the shares' team size is read here).
    const bool unbalanced = state_.shares.team() != team_size();
#pragma omp barrier
    if (stale) {
      rebuild_lists(state_.packed_x);
    } else if (unbalanced) {
      balance_shares();
    }
    observe(PairPass::viscosity, viscosity_lists);
    if (ApplyViscosityAndPredict(state_, params_, dt, viscosity_lists, totals_) > drift_limit2_) {
      rebuild_lists(state_.packed_pred);
    }
    if (params_.springs) {
      observe(PairPass::springs, ListKind::verlet);
      if (ApplyViscoelasticSprings(state_, params_, dt, totals_) > drift_limit2_) rebuild_lists(state_.packed_pred);
    }
    observe(PairPass::density, ListKind::verlet);
    ComputeDensities(state_, params_, b, close_margin_);
    observe(PairPass::displacement, ListKind::close);
    ApplyRelaxationDisplacements(state_, params_, b, dt);
    RecomputeVelocitiesAndResolveContacts(state_, params_, b, dt, totals_);
  }
  state_.shares.adapt();
  const PassTotals c = totals_.total();
  substep_totals_.merge(c);
  max_speed_ = std::sqrt(c.speed2);
  drift2_ = c.drift2;
  moved2_ = c.moved2;
}

bool Simulation::step() {
  if (nan_) return false;
  const float dt_scene = static_cast<float>(1.0 / params_.rate);
  const float dt_cfl = params_.cfl * params_.h / (params_.sound_speed + max_speed_);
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
  substep_totals_ = {};
  substep_overflow_ = 0;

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
    if (substep_totals_.first_bad_id != std::numeric_limits<uint32_t>::max()) {
      nan_ = NanReport{step_index_ + 1, substep_totals_.first_bad_id};
      return false;
    }
  }
  pose_start_ = pose_end_;
  for (auto& g : given_velocity_) g.reset();
  ++step_index_;
  last_.substeps = substeps;
  last_.cfl_limited = wanted > substeps;
  last_.max_speed = max_speed_;
  last_.contacts = substep_totals_.contacts;
  last_.penetrations = substep_totals_.penetrations;
  last_.neighbour_overflow = substep_overflow_;
  return true;
}

}  // namespace arfluid::sim
