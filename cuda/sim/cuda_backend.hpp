// The CUDA backend of the substep sequence (src/sim/solver_backend.hpp): the
// particles live on the GPU, each pass is a kernel of cuda/sim/ (the twin of
// the CPU file of the same name), all enqueued on one stream.
//
// Neighbour search: after the prediction (which reads the last substep's
// lists) the particles are sorted by the cells of their predicted positions,
// the first density pass makes the close lists on that grid, and the later
// pair passes read them while they hold (close_lists.cuh), all tested on the
// device, so no substep waits for the host. The host waits once per scene step, for the
// step's totals (contacts, penetrations, top speed, the first non-finite id),
// and when it reads the particles (download). Device memory is allocated once,
// for the scene's particles and grid; every CUDA call and launch is checked
// (CudaError names the call). Results are the same bits on every run: sums are
// gathers in the sorted order, reductions are integer atomics.
//
// Scenes it does not run (`unsupported_reason`): viscoelastic springs, more
// than kMaxSolids solids.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <cuda_runtime_api.h>

#include "cuda/sim/device_scene.hpp"
#include "cuda/sim/neighbour_grid.hpp"
#include "sim/scene.hpp"
#include "sim/solid.hpp"
#include "sim/solver_backend.hpp"

namespace arfluid::cuda::sim {

// The solid as the kernels take it (R row-major).
DeviceSolid device_solid(const arfluid::sim::Solid& s);

// Why this backend cannot run the scene, or empty when it can.
std::string unsupported_reason(const arfluid::sim::SceneDesc& scene);

// How the backend lays out its search. cells_per_h: the grid's cells per h
// along an axis (1: cells of h, 27 or more searched; 2: halves of h); 0, the
// default, takes 1 for scenes of wide_particles and more and 2 below: with
// the wide kernels 1.557 against 1.605 ms a substep at 1 M particles, at
// 100 k 0.38 against 0.36 (profiling/cuda.md, session 17).
// list_margin: the close lists' margin, in h (close_lists.cuh): every pair
// within h + m is listed, and a particle that moved m/2 from its list is a
// mover, whose neighbours search the grid. 0.015 (at 1 M particles 1.196
// against 1.209 ms a substep for 0.02, 1.294 against 1.305 in the splash,
// 100 k the same; profiling/cuda.md, session 22).
// wide_particles: from this many particles on, the pair passes run kernels
// built for more blocks an SM (fewer registers; clavet2005.cu): faster at
// 1 M particles, slower at 100 k (profiling/cuda.md, session 17).
// x_splits: each cell split into that many slabs along x, so that a row's
// search ends nearer the ball's extent (fewer candidates, as many rows); 0,
// the default, splits in 2 for scenes of wide_particles and more and not
// below: at 1 M particles the list-making pass 0.480 against 0.540 ms, at
// 100 k (halves of h) 0.40 against 0.39 ms a substep (profiling/cuda.md,
// session 18).
// fused_contacts: the substep's last relaxation pass and the velocities and
// contacts run as one kernel (relaxation_and_contacts); off, as two, with
// the same bits (a test compares them).
// programmatic_launch: on a GPU that has it (compute capability 9.0), the
// one-thread kernels between the passes are launched so that they are
// scheduled while the pass before them finishes (cuda/launch.cuh); the same
// work in the same order, so the same bits (a test compares them).
struct CudaOptions {
  int cells_per_h = 0;
  float list_margin = 0.015f;
  int wide_particles = 1 << 18;
  int x_splits = 0;
  bool fused_contacts = true;
  bool programmatic_launch = true;
};

class CudaBackend final : public arfluid::sim::SolverBackend {
 public:
  // Uploads the particles and tables and computes the initial densities.
  // Throws CudaError (no device, out of memory) or std::invalid_argument for a
  // scene it does not run.
  explicit CudaBackend(const arfluid::sim::SolverSetup& setup, const CudaOptions& options = {});
  ~CudaBackend() override;
  CudaBackend(const CudaBackend&) = delete;
  CudaBackend& operator=(const CudaBackend&) = delete;

  const char* name() const override { return "cuda"; }
  std::string describe() const override { return description_; }

  void begin_step() override;
  void begin_substep(std::span<const arfluid::sim::Solid> solids) override;
  void run(const std::function<void()>& passes) override;
  void viscosity_and_predict(float dt) override;
  void springs(float dt) override;
  void densities() override;
  void relaxation_displacements(float dt) override;
  void velocities_and_contacts(float dt) override;
  // One kernel (clavet2005.hpp): the last relaxation, then each particle's velocity and contacts.
  void relaxation_and_contacts(float relaxation_dt, float dt) override;
  bool failed_mid_step() const override { return false; }  // known at end_step()
  arfluid::sim::StepTotals end_step() override;

  void download(arfluid::sim::FluidState& state) override;
  // The host state's velocities, in this backend's order (the state is the last download()).
  void upload_velocities(const arfluid::sim::FluidState& state) override;
  void wait() override;
  uint64_t list_builds() const override { return grid_builds_; }
  float list_skin() const override { return 0.0f; }  // no Verlet skin: the grid is rebuilt every substep
  void set_pair_pass_observer(arfluid::sim::PairPassObserver f) override;

  // Whether the later pair passes of a substep read the close lists (the
  // default) or search the grid like the first (close_lists.cuh); the same
  // bits either way, which a test checks.
  void use_close_lists(bool on) { params_.close_lists = on ? 1 : 0; }

  // The close lists as the device sees them now (waits for the stream), for
  // benchmarks: the margin they were made with and the farthest any particle
  // has moved from them (both in h), the pair passes so far that found
  // them stale, and the particles of those passes that searched the grid
  // (the others, no movers, read their lists: close_lists.cuh).
  struct ListState {
    float margin_over_h = 0, drift_over_h = 0;
    uint32_t grid_passes = 0;
    uint64_t grid_particles = 0;
  };
  ListState list_state();

  // The stream every pass is enqueued on (benchmarks record events on it).
  cudaStream_t stream() const { return stream_; }
  // viscosity_and_predict(dt) is predict(dt) then sort_by_cell():
  // apart, for benchmarks that time each pass and the grid rebuild alone.
  // sort_by_cell() sorts by the keys predict() wrote and leaves v, x and id
  // in their order before it until the velocities pass writes them sorted
  // (neighbour_grid.hpp): call it right after predict().
  void predict(float dt);
  void sort_by_cell();
  // The particles' positions on the device (x, y, z of float4 records, in the
  // grid's order, which is also the host state's), for the GPU mesher; current
  // once wait() or end_step() has returned (between steps: within a substep,
  // from its sort to its velocities pass, x is in the order before the sort).
  const float4* device_positions() const { return particles_.x; }

 private:
  // Device (and pinned host) memory, freed when the backend goes, also when
  // its constructor throws half-way.
  struct Allocations {
    std::vector<void*> device, pinned;
    ~Allocations();
    template <class T>
    T* device_array(size_t count);
    template <class T>
    T* pinned_array(size_t count);
  };
  void reset_totals_field(size_t offset, size_t bytes, int value);
  // The totals copied to pinned host memory, once the stream has run up to here.
  const DeviceTotals& read_totals();

  Allocations memory_;
  cudaStream_t stream_ = nullptr;
  std::string description_;
  DeviceParticles particles_;
  GridBuffers grid_buffers_;
  DeviceGrid grid_{};
  DeviceParams params_{};
  DeviceBoundaries boundaries_{};
  DeviceTotals* totals_ = nullptr;       // device
  DeviceTotals* totals_host_ = nullptr;  // pinned
  // Pinned staging of the particles copied back.
  float4* x_host_ = nullptr;
  float4* v_host_ = nullptr;
  uint32_t* id_host_ = nullptr;
  float* density_host_ = nullptr;
  uint64_t grid_builds_ = 0;
  // A relaxation pass has run in this substep: x_relaxed holds its result,
  // but for the last one when fused with the contacts (the next densities()
  // comes after a sort).
  bool relaxed_ = false;
  bool fused_contacts_ = true;
  bool constructed_ = false;  // past the constructor's sort (sort_by_cell)
};

std::unique_ptr<arfluid::sim::SolverBackend> make_cuda_backend(const arfluid::sim::SolverSetup& setup);

}  // namespace arfluid::cuda::sim
