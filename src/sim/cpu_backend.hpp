// The CPU backend of the substep sequence: the Clavet 2005 passes
// (clavet2005.hpp, contacts.hpp) as orphaned OpenMP loops inside one parallel
// region per substep, over Verlet neighbour lists that it rebuilds only when a
// particle may have drifted half the skin from where they were built
// (README.md, "One substep"). The results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "sim/clavet2005.hpp"
#include "sim/neighbour_grid.hpp"
#include "sim/solver_backend.hpp"
#include "sim/thread_totals.hpp"

namespace arfluid::sim {

class CpuBackend final : public SolverBackend {
 public:
  // Builds the lists of the initial particles and their densities.
  explicit CpuBackend(const SolverSetup& setup);

  const char* name() const override { return "cpu"; }
  std::string describe() const override;

  void begin_step() override;
  void begin_substep(std::span<const Solid> solids) override;
  void run(const std::function<void()>& passes) override;
  void viscosity_and_predict(float dt) override;
  void springs(float dt) override;
  void densities() override;
  void relaxation_displacements(float dt) override;
  void velocities_and_contacts(float dt) override;
  bool failed_mid_step() const override;
  StepTotals end_step() override;

  void download(FluidState&) override {}
  void upload_velocities(const FluidState& state) override;
  void wait() override {}
  uint64_t list_builds() const override { return list_builds_; }
  float list_skin() const override { return skin_; }
  void set_pair_pass_observer(PairPassObserver f) override { observer_ = std::move(f); }

 private:
  // Inside the parallel region: grid, re-order by cell (x, v, x_prev, ids,
  // springs; positions packed into `packed_positions`), neighbour lists.
  void rebuild_lists(std::vector<float>& packed_positions);
  void sort_by_cell(std::vector<float>& packed_positions);
  void balance_shares();
  void observe(PairPass pass, ListKind lists);
  // After each substep's region: the totals into the step's, the drift and list state.
  void end_substep();

  FluidState& state_;
  const SimParameters& params_;
  Boundaries boundaries_;
  NeighbourGrid grid_;
  Eigen::Vector3f grid_lo_, grid_hi_;
  ThreadTotals totals_;
  PassTotals step_totals_;     // contacts, penetrations, NaN of this step's substeps
  uint64_t step_overflow_ = 0;  // neighbours dropped by this step's list builds
  float speed2_ = 0;            // max |v|² at the end of the last substep
  float skin_ = 0;          // Verlet skin of the neighbour lists (m)
  float drift_limit2_ = 0;  // (skin/2)², less a rounding margin
  float drift2_ = 0;        // max |x − x_build|² at the end of the last substep
  float close_margin_ = 0;  // the close lists' radius is h + this (m)
  float moved_limit2_ = 0;  // (margin/2)², less a rounding margin
  float moved2_ = 0;        // max |x − x_pred|² at the end of the last substep
  bool stale_ = false;      // this substep starts with a list rebuild
  bool relaxed_ = false;    // a displacement pass has run in this substep (a further one refreshes packed_pred first)
  ListKind viscosity_lists_ = ListKind::verlet;
  uint64_t list_builds_ = 0;
  std::vector<uint32_t> id_tmp_, cell_tmp_;  // permutation scratch of id and grid_.particle_cell
  std::vector<Eigen::Vector3f> prev_tmp_;
  // Permutation scratch of the spring slots.
  std::vector<uint32_t> spring_partner_tmp_;
  std::vector<float> spring_rest_tmp_;
  std::vector<uint8_t> spring_count_tmp_;
  PairPassObserver observer_;
};

std::unique_ptr<SolverBackend> make_cpu_backend(const SolverSetup& setup);

}  // namespace arfluid::sim
