// The seam between the one substep sequence (`Simulation::substep`) and the
// hardware that runs its passes: the CPU (cpu_backend.hpp, OpenMP) or an NVIDIA
// GPU (cuda/sim/cuda_backend.hpp).
//
// `Simulation` owns the particle state (`FluidState`, host memory), the solids'
// motion, the substep count and the statistics; a backend owns whatever it
// needs to run the passes (the CPU's neighbour grid and Verlet lists, the GPU's
// device copy of the particles) and decides when its neighbour search is
// rebuilt. The sequence calls, per substep, in this order:
//   begin_substep(solids)          the solids where they are in this substep
//   run([&] {                      CPU: on every thread of one OpenMP team; GPU: once, enqueueing
//     viscosity_and_predict(dt)    Clavet 2005 Alg. 1 lines 2-8 (lists made fit first)
//     springs(dt)                  Alg. 3-4, scenes with springs only
//     densities()                  Alg. 2, first loop, with Harada wall weights
//     relaxation_displacements(dt) Alg. 2, second loop
//     velocities_and_contacts(dt)  Alg. 1 line 11, contact projection, NaN check
//   })
// (the substep's last relaxation pass and the velocities come as one call,
// relaxation_and_contacts(dt_m, dt), which a backend may run as one pass
// over the particles: the GPU does; by default it is the two calls),
// and per scene step begin_step() before its substeps and end_step() after,
// which is where the step's totals come back to the host (a GPU is waited
// for once per scene step, not per substep). `failed_mid_step()` lets a
// backend whose totals are on the host stop at the first substep gone bad.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

#include "sim/fluid_state.hpp"
#include "sim/parameters.hpp"
#include "sim/scene.hpp"
#include "sim/solid.hpp"
#include "sim/wall_weight.hpp"

namespace arfluid::sim {

// What a backend is built from; the references outlive it (Simulation owns them).
struct SolverSetup {
  FluidState& state;  // filled with the initial particles, at rest
  const SimParameters& params;
  const Aabb& container;
  const WallWeight& wall_weight;
  std::span<const Solid> solids;  // at their t = 0 poses
};

// The pair passes of a substep, in order, and the positions each evaluates pairs at.
enum class PairPass {
  viscosity,     // the substep's start positions
  springs,       // the predicted positions (scenes with springs)
  density,       // the predicted positions, after the springs
  displacement,  // the same
};

// Called by one thread before each pair pass, once the lists are fit for it,
// with the state's x holding the positions the pass evaluates pairs at and the
// lists it reads (tests check the lists' invariant with it).
using PairPassObserver = std::function<void(PairPass, const FluidState&, ListKind)>;

// A scene step's totals over its substeps.
struct StepTotals {
  float speed2 = 0;           // max |v|² at the end of the last substep (m²/s²)
  uint64_t contacts = 0;      // particle projections
  uint64_t penetrations = 0;  // particles left inside a solid or outside the container
  uint64_t neighbour_overflow = 0;
  uint32_t first_bad_id = std::numeric_limits<uint32_t>::max();  // lowest id gone non-finite
};

class SolverBackend {
 public:
  virtual ~SolverBackend() = default;

  virtual const char* name() const = 0;  // "cpu", "cuda"
  // One line on the hardware (CPU model and threads, or the GPU and driver).
  virtual std::string describe() const = 0;

  virtual void begin_step() = 0;
  virtual void begin_substep(std::span<const Solid> solids) = 0;
  virtual void run(const std::function<void()>& passes) = 0;
  virtual void viscosity_and_predict(float dt) = 0;
  virtual void springs(float dt) = 0;
  virtual void densities() = 0;
  virtual void relaxation_displacements(float dt) = 0;
  virtual void velocities_and_contacts(float dt) = 0;
  virtual void relaxation_and_contacts(float relaxation_dt, float dt) {
    relaxation_displacements(relaxation_dt);
    velocities_and_contacts(dt);
  }
  virtual bool failed_mid_step() const = 0;
  virtual StepTotals end_step() = 0;

  // The host state up to date (the GPU copies its particles back when they changed).
  virtual void download(FluidState& state) = 0;
  // Takes the host state's velocities as they are (Simulation::add_velocity);
  // a backend that cannot throws std::logic_error.
  virtual void upload_velocities(const FluidState& state) {
    (void)state;
    throw std::logic_error(std::string(name()) + ": velocities cannot be set from the host");
  }
  // Everything enqueued has finished (benchmarks time batches of substeps with it).
  virtual void wait() = 0;

  // Neighbour-search rebuilds since construction, and the lists' skin (m).
  virtual uint64_t list_builds() const = 0;
  virtual float list_skin() const = 0;
  // Backends whose lists live on the host call it (the CPU's); others throw std::logic_error.
  virtual void set_pair_pass_observer(PairPassObserver f) = 0;
};

using BackendFactory = std::function<std::unique_ptr<SolverBackend>(const SolverSetup&)>;

}  // namespace arfluid::sim
