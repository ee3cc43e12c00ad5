// `arfluid bench sim`: solver throughput at several particle counts.
//
//   arfluid bench sim [--particles 1000,10000,100000] [--seconds S] [--warmup S] [--backend cpu|cuda|auto]
//
// A "step" is ONE SOLVER SUBSTEP; the scene step of 1/rate s and its substep
// count are printed beside it, and the stretch of simulated time the timing
// covered (after --warmup s of the dam break, 0.1 by default: a later warm-up
// times the wave on the far wall instead of the column's collapse). The
// benchmark itself (scene, warm-up, batches, medians) is sim/bench_scene.hpp. Threads: OpenMP's (OMP_NUM_THREADS; all
// cores by default). The default backend is the CPU's; on CUDA each batch is
// timed to its completion (the host waits for the GPU at the batch's end).
// SIGINT/SIGTERM stop it after the count in hand: the rows measured are
// printed, the exit is 128 + the signal.
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/stop_signal.hpp"
#include "runtime/errors.hpp"
#include "sim/backend_choice.hpp"
#include "sim/bench_scene.hpp"
#include "sim/scene_file.hpp"

namespace arfluid::app {

namespace {

struct BenchSimOptions {
  std::vector<long long> particles{1000, 10000, 100000};
  double seconds = 3.0;
  double warmup = sim::kBenchWarmup;
  std::string backend = "cpu";
};

int run_bench_sim(const BenchSimOptions& o) {
  if (o.particles.empty()) throw InputError("--particles", "needs at least one count");
  for (long long n : o.particles) {  // before anything is allocated
    const std::string memory = sim::particle_memory_fault(static_cast<double>(n));
    if (!memory.empty()) throw InputError("--particles", memory + ": use a smaller count");
  }
  const sim::BackendPick backend = sim::pick_backend(o.backend, sim::bench_scene(static_cast<size_t>(o.particles.front())));
  if (!backend.note.empty()) std::fprintf(stderr, "arfluid: bench sim: %s\n", backend.note.c_str());
  sim::print_bench_header(stdout);
  std::fflush(stdout);
  const StopPolling polling("arfluid: bench sim: stopping after the particle count in hand (Ctrl-C again ends at once)\n");
  bool described = false;
  size_t done = 0;
  for (long long n : o.particles) {
    if (stop_requested())
      return report_stopped("bench sim", std::to_string(done) + " of " + std::to_string(o.particles.size()) +
                                             " particle counts; the rows above are complete");
    std::string line;
    const sim::BenchResult r = sim::bench_substeps(static_cast<size_t>(n), o.seconds, backend.factory, &line, o.warmup);
    if (!described) std::printf("bench sim: backend %s\n", line.c_str());
    described = true;
    sim::print_bench_row(stdout, r);
    std::fflush(stdout);
    ++done;
  }
  if (stop_requested()) return report_stopped("bench sim", "all " + std::to_string(done) + " particle counts");
  return 0;
}

}  // namespace

void register_bench_sim(CLI::App& bench, CommandFn& run) {
  auto opts = std::make_shared<BenchSimOptions>();
  CLI::App* cmd = bench.add_subcommand("sim", "SPH solver: steps/s and ms/step at several particle counts");
  cmd->add_option("--particles", opts->particles, "Particle counts, comma-separated")->delimiter(',')->capture_default_str()
      ->check(integer_in(8, 20'000'000));
  cmd->add_option("--seconds", opts->seconds, "Timing per count (s)")->capture_default_str()->check(real_in(0, 3600, true));
  cmd->add_option("--warmup", opts->warmup, "Simulated time run before the timing (s; at least one scene step)")
      ->capture_default_str()
      ->check(real_in(0, sim::kMaxBenchWarmup));
  cmd->add_option("--backend", opts->backend, "cpu, cuda or auto (auto: cuda when built and a device is present)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cpu", "cuda", "auto"}));
  cmd->callback([opts, &run] { run = [opts] { return run_bench_sim(*opts); }; });
}

}  // namespace arfluid::app
