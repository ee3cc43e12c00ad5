// The CPU backend: OpenMP passes over Verlet lists (see cpu_backend.hpp).
#include "sim/cpu_backend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "runtime/machine.hpp"
#include "sim/contacts.hpp"

namespace arfluid::sim {

namespace {

// Verlet skin of the neighbour lists and margin of the close lists, relative to
// h (see Simulation::substep), chosen by timing issue 18's dam break
// (profiling/sim.md, session 12): a wider skin rebuilds less often but
// lengthens the lists' first passes, a wider margin the other pair passes. A
// list of radius 1.45 h holds ~100 neighbours at rest density (a cubic lattice
// 92), clear of kMaxNeighbours (124); 1.5 h overflowed in the dam break.
constexpr float kSkinOverH = 0.45f;
constexpr float kCloseMarginOverH = 0.08f;

template <class T, int Stride>
void copy_slots(const std::vector<T>& from, size_t i, std::vector<T>& to, size_t k) {
  std::copy_n(&from[i * Stride], Stride, &to[k * Stride]);
}

}  // namespace

CpuBackend::CpuBackend(const SolverSetup& setup)
    : state_(setup.state), params_(setup.params), boundaries_{setup.container, setup.solids, &setup.wall_weight} {
  // The grid covers the container and a margin of cells around it.
  grid_lo_ = setup.container.min - Eigen::Vector3f::Constant(params_.h);
  grid_hi_ = setup.container.max + Eigen::Vector3f::Constant(params_.h);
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
  rebuild_lists(state_.packed_x);
  state_.packed_pred = state_.packed_x;
  ComputeDensities(state_, params_, boundaries_, close_margin_);
  list_builds_ = 0;
  step_overflow_ = 0;
}

std::string CpuBackend::describe() const {
  return "cpu: " + cpu_model() + ", " + std::to_string(std::thread::hardware_concurrency()) + " logical CPUs";
}

void CpuBackend::sort_by_cell(std::vector<float>& packed_positions) {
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

void CpuBackend::observe(PairPass pass, ListKind lists) {
  if (!observer_) return;
#pragma omp single
  observer_(pass, state_, lists);
}

void CpuBackend::rebuild_lists(std::vector<float>& packed_positions) {
  const float radius = params_.h + skin_;
#pragma omp single
  {
    // Cells of the radius: 3³ cells, nine rows of three cells, each row one index
    // range that the list build tests sixteen (or four) candidates at a time;
    // fewer, longer rows cost less than the 5³ cells of half the radius
    // (profiling/sim.md, session 12).
    grid_.build(state_.x, radius, grid_lo_, grid_hi_);
    ++list_builds_;
  }
  sort_by_cell(packed_positions);
  BuildNeighbourLists(state_, grid_, radius, step_overflow_, state_.lanes);
  balance_shares();
}

void CpuBackend::balance_shares() {
  // A particle costs about 8 list entries' worth besides its list (walls, contacts).
#pragma omp single
  state_.shares.balance(state_.neighbour_count, static_cast<int>(state_.size()), team_size(), 8);
}

void CpuBackend::begin_step() {
  step_totals_ = {};
  step_overflow_ = 0;
}

void CpuBackend::begin_substep(std::span<const Solid> solids) {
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
  boundaries_.solids = solids;
  state_.lanes = widest_lanes();
  stale_ = drift2_ > drift_limit2_;
  relaxed_ = false;
  viscosity_lists_ = !stale_ && moved2_ < moved_limit2_ ? ListKind::close : ListKind::verlet;
  totals_.reserve();
}

void CpuBackend::run(const std::function<void()>& passes) {
#pragma omp parallel
  passes();
  end_substep();
}

void CpuBackend::viscosity_and_predict(float dt) {
  // Every thread tests before any may rebalance (the shares' team size is read here).
  const bool unbalanced = state_.shares.team() != team_size();
#pragma omp barrier
  if (stale_) {
    rebuild_lists(state_.packed_x);
  } else if (unbalanced) {
    balance_shares();
  }
  observe(PairPass::viscosity, viscosity_lists_);
  if (ApplyViscosityAndPredict(state_, params_, dt, viscosity_lists_, totals_) > drift_limit2_) {
    rebuild_lists(state_.packed_pred);
  }
}

void CpuBackend::springs(float dt) {
  observe(PairPass::springs, ListKind::verlet);
  if (ApplyViscoelasticSprings(state_, params_, dt, totals_) > drift_limit2_) rebuild_lists(state_.packed_pred);
}

void CpuBackend::densities() {
  // A further relaxation pass of the substep: its positions are where the last
  // displacement put them (x), which the pair loops read from packed_pred.
  // Its pairs within h are in the close lists while every particle has moved
  // less than margin/2 since the last density pass (as for the viscosity pass).
  ListKind lists = ListKind::verlet;
  if (relaxed_) {
    const PassTotals t = RefreshPredicted(state_, totals_);
    if (t.moved2 < moved_limit2_) {
      lists = ListKind::close;
    } else if (t.drift2 > drift_limit2_) {
      rebuild_lists(state_.packed_pred);
    }
  }
  observe(PairPass::density, lists);
  ComputeDensities(state_, params_, boundaries_, close_margin_, lists);
}

void CpuBackend::relaxation_displacements(float dt) {
  observe(PairPass::displacement, ListKind::close);
  ApplyRelaxationDisplacements(state_, params_, boundaries_, dt);
  // One thread writes the flag the team reads next (the single's barrier publishes it).
#pragma omp single
  relaxed_ = true;
}

void CpuBackend::velocities_and_contacts(float dt) {
  RecomputeVelocitiesAndResolveContacts(state_, params_, boundaries_, dt, totals_);
}

void CpuBackend::end_substep() {
  state_.shares.adapt();
  const PassTotals c = totals_.total();
  step_totals_.merge(c);
  speed2_ = c.speed2;
  drift2_ = c.drift2;
  moved2_ = c.moved2;
}

bool CpuBackend::failed_mid_step() const { return step_totals_.first_bad_id != std::numeric_limits<uint32_t>::max(); }

StepTotals CpuBackend::end_step() {
  StepTotals t;
  t.speed2 = speed2_;
  t.contacts = step_totals_.contacts;
  t.penetrations = step_totals_.penetrations;
  t.neighbour_overflow = step_overflow_;
  t.first_bad_id = step_totals_.first_bad_id;
  return t;
}

void CpuBackend::upload_velocities(const FluidState& state) {
  // The state is this backend's own; the passes read neighbours' velocities from packed_v.
  for (size_t i = 0; i < state.size(); ++i) store_packed(state_.packed_v, i, state.v[i]);
}

std::unique_ptr<SolverBackend> make_cpu_backend(const SolverSetup& setup) { return std::make_unique<CpuBackend>(setup); }

}  // namespace arfluid::sim
