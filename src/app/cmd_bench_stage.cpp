// `arfluid bench stage`: the sim + mesh stage in real time, as the live app's
// sim stage runs it, without camera or renderer.
//
//   arfluid bench stage [--particles 100000] [--steps 600] [--rate 120] [--mesh-every 4]
//                       [--backend cpu|cuda|auto] [--mode serial|pipelined|both]
//
// The bench dam break (sim/bench_scene.hpp) of about --particles particles,
// stepped one scene step of 1/rate s (all its CFL substeps) after another, as
// fast as it goes, with a surface every --mesh-every steps on the same
// backend (a CUDA simulation is meshed on the device: mesh/surface_backend.hpp).
//   serial     the mesh is built in the step that made the particles (the
//              live app's sim stage does this): the step is on time when its
//              simulation and its mesh took at most 1/rate s together;
//   pipelined  the step keeps a copy of the particles (device to device on
//              CUDA) and a second thread builds the mesh from it while the
//              next steps simulate: the step is on time when its simulation
//              and the hand-off (with any wait for the mesh before) took at
//              most 1/rate s, the mesh when it was done within 1/rate s of
//              its hand-off (the surface is then at most two steps old).
// Prints the machine and backend, then one line per mode. SIGINT/SIGTERM stop
// it after the step in hand (exit 128 + the signal).
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/stop_signal.hpp"
#include "mesh/surface_backend.hpp"
#include "runtime/errors.hpp"
#include "runtime/machine.hpp"
#include "sim/backend_choice.hpp"
#include "sim/bench_scene.hpp"
#include "sim/scene_file.hpp"
#include "sim/simulation.hpp"

namespace arfluid::app {

namespace {

using Clock = std::chrono::steady_clock;

struct BenchStageOptions {
  long long particles = 100000;
  int steps = 600;
  double rate = 120;
  int mesh_every = 4;
  std::string backend = "auto";
  std::string mode = "both";
};

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Sorted copy's element at fraction q (0: min, 1: max).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

struct StageResult {
  std::vector<double> step_ms, mesh_ms;  // mesh: its build (serial) or hand-off to done (pipelined)
  int substeps = 0;
  size_t triangles = 0;
  bool stopped = false;
};

// The liquid's surface on a second thread, from the particles the step kept.
class MeshThread {
 public:
  explicit MeshThread(mesh::SurfaceBackend& surface) : surface_(surface), thread_([this] { loop(); }) {}
  ~MeshThread() {
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return !job_; });
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  MeshThread(const MeshThread&) = delete;
  MeshThread& operator=(const MeshThread&) = delete;

  // Waits for the mesh before, keeps the simulation's particles and starts the next.
  void hand_off(const sim::Simulation& simulation) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !job_; });
    if (failed_) std::rethrow_exception(failed_);
    surface_.keep(simulation);
    handed_ = Clock::now();
    job_ = true;
    cv_.notify_all();
  }
  // Waits for the last mesh; hand-off to done of every mesh.
  std::vector<double> finish(size_t& triangles) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !job_; });
    if (failed_) std::rethrow_exception(failed_);
    triangles = mesh_.triangle_count();
    return done_ms_;
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      cv_.wait(lock, [&] { return job_ || stop_; });
      if (!job_) return;
      const Clock::time_point t0 = handed_;
      lock.unlock();
      std::exception_ptr failed;
      try {
        surface_.build_kept(mesh_);
      } catch (...) {
        failed = std::current_exception();
      }
      const double ms = ms_since(t0);
      lock.lock();
      if (failed) failed_ = failed;
      done_ms_.push_back(ms);
      job_ = false;
      cv_.notify_all();
    }
  }

  mesh::SurfaceBackend& surface_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool job_ = false, stop_ = false;
  Clock::time_point handed_;
  std::vector<double> done_ms_;
  std::exception_ptr failed_;
  mesh::Mesh mesh_;
  std::thread thread_;  // last: starts once the rest is built
};

StageResult run_stage(const BenchStageOptions& o, const sim::BackendPick& backend, bool pipelined) {
  sim::SceneDesc scene = sim::bench_scene(static_cast<size_t>(o.particles));
  scene.rate = o.rate;
  sim::Simulation simulation(scene, "bench scene", backend.factory);
  mesh::SurfaceParams params;
  params.particle_spacing = scene.particle_spacing;
  const std::unique_ptr<mesh::SurfaceBackend> surface = mesh::pick_surface_backend(backend.name).factory(params);
  StageResult r;
  mesh::Mesh m;
  std::unique_ptr<MeshThread> mesher;
  if (pipelined) mesher = std::make_unique<MeshThread>(*surface);
  for (int k = 0; k < o.steps; ++k) {
    if (stop_requested()) {
      r.stopped = true;
      break;
    }
    const Clock::time_point t0 = Clock::now();
    if (!simulation.step()) throw std::runtime_error("the bench scene went non-finite at step " + std::to_string(k + 1));
    r.substeps += simulation.last_step().substeps;
    if (k % o.mesh_every == 0) {
      if (pipelined) {
        mesher->hand_off(simulation);
      } else {
        const Clock::time_point m0 = Clock::now();
        surface->build(simulation, m);
        r.mesh_ms.push_back(ms_since(m0));
      }
    }
    r.step_ms.push_back(ms_since(t0));
  }
  if (pipelined) {
    r.mesh_ms = mesher->finish(r.triangles);
  } else {
    r.triangles = m.triangle_count();
  }
  return r;
}

void print_stage(const char* mode, const StageResult& r, double budget_ms) {
  const size_t steps = r.step_ms.size();
  const auto within = [&](const std::vector<double>& v) {
    return static_cast<size_t>(std::count_if(v.begin(), v.end(), [&](double ms) { return ms <= budget_ms; }));
  };
  std::printf("%-9s %6zu %8.1f %9.3f %9.3f %9.3f %9.2f %% %9.3f %9.3f %9.2f %% %9zu\n", mode, steps,
              steps ? static_cast<double>(r.substeps) / static_cast<double>(steps) : 0.0, quantile(r.step_ms, 0.5),
              quantile(r.step_ms, 0.99), quantile(r.step_ms, 1.0), steps ? 100.0 * within(r.step_ms) / steps : 0.0,
              quantile(r.mesh_ms, 0.5), quantile(r.mesh_ms, 1.0),
              r.mesh_ms.empty() ? 0.0 : 100.0 * within(r.mesh_ms) / r.mesh_ms.size(), r.triangles);
  std::fflush(stdout);
}

int run_bench_stage(const BenchStageOptions& o) {
  const std::string memory = sim::particle_memory_fault(static_cast<double>(o.particles));
  if (!memory.empty()) throw InputError("--particles", memory + ": use a smaller count");
  const sim::BackendPick backend = sim::pick_backend(o.backend, sim::bench_scene(static_cast<size_t>(o.particles)));
  if (!backend.note.empty()) std::fprintf(stderr, "arfluid: bench stage: %s\n", backend.note.c_str());
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  const double budget_ms = 1e3 / o.rate;
  std::printf("bench stage: %u logical CPUs, %s, load average %.2f; solver threads %d; backend %s\n",
              std::thread::hardware_concurrency(), cpu_model().c_str(), load_average(), threads, backend.name.c_str());
  std::printf("bench stage: dam break of about %lld particles, %d scene steps at %g Hz (budget %.3f ms a step), a mesh "
              "every %d steps on the same backend\n",
              o.particles, o.steps, o.rate, budget_ms, o.mesh_every);
  std::printf("%-9s %6s %8s %9s %9s %9s %11s %9s %9s %11s %9s\n", "mode", "steps", "sub/step", "step p50", "step p99",
              "step max", "on time", "mesh p50", "mesh max", "mesh ok", "triangles");
  std::fflush(stdout);
  const StopPolling polling("arfluid: bench stage: stopping after the step in hand (Ctrl-C again ends at once)\n");
  for (const bool pipelined : {false, true}) {
    if ((pipelined && o.mode == "serial") || (!pipelined && o.mode == "pipelined")) continue;
    const StageResult r = run_stage(o, backend, pipelined);
    print_stage(pipelined ? "pipelined" : "serial", r, budget_ms);
    if (r.stopped) return report_stopped("bench stage", std::to_string(r.step_ms.size()) + " steps of the " +
                                                            (pipelined ? "pipelined" : "serial") + " run");
  }
  std::printf("ms a step: its simulation and (serial) its mesh or (pipelined) the hand-off; mesh: its build (serial) or "
              "hand-off to done (pipelined); on time: within 1/rate s\n");
  return 0;
}

}  // namespace

void register_bench_stage(CLI::App& bench, CommandFn& run) {
  auto o = std::make_shared<BenchStageOptions>();
  CLI::App* cmd = bench.add_subcommand("stage", "The sim + mesh stage in real time: steps on time at a scene rate, a mesh every few steps");
  cmd->add_option("--particles", o->particles, "Particles of the bench dam break")->capture_default_str()
      ->check(integer_in(8, 20'000'000));
  cmd->add_option("--steps", o->steps, "Scene steps")->capture_default_str()->check(integer_in(1, 10'000'000));
  cmd->add_option("--rate", o->rate, "Scene steps a second")->capture_default_str()->check(real_in(1, 10000));
  cmd->add_option("--mesh-every", o->mesh_every, "A surface every this many steps")->capture_default_str()
      ->check(integer_in(1, 1'000'000));
  cmd->add_option("--backend", o->backend, "cpu, cuda or auto (auto: cuda when built and a device is present)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cpu", "cuda", "auto"}));
  cmd->add_option("--mode", o->mode, "serial (the mesh in its step), pipelined (on a second thread, a step behind) or both")
      ->capture_default_str()
      ->check(CLI::IsMember({"serial", "pipelined", "both"}));
  cmd->callback([o, &run] { run = [o] { return run_bench_stage(*o); }; });
}

}  // namespace arfluid::app
