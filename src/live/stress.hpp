// `arfluid stress`: the real live pipeline (synthetic source, CPU simulation,
// offscreen Vulkan) run in real time while faults are injected, and its
// invariants checked as it goes.
//
// Faults, drawn from a seeded generator (the same seed gives the same plan):
//   - random stalls in each stage (5-80 ms, about one unit of work in 40),
//     the mesh thread's too: every other cycle builds the surface there
//     (LiveOptions::mesh_thread), the others in the sim step;
//   - a source that stops and restarts (200-600 ms without frames, about one
//     frame in 90), after which the frames it owes arrive as a burst;
//   - a mesh consumer slower than its producer (the renderer takes 50 ms a
//     frame, slower than the 33 ms camera, for 1 s of every cycle);
//   - start/stop cycles: the whole pipeline is built, started, run for 2-4 s
//     and stopped, again and again until the duration is spent.
// Invariants:
//   - every frame the source gave is accounted for: rendered, or counted as
//     dropped at a named queue (camera buffers, capture->pose, pose->render);
//   - frame order is kept: the renderer sees frame ids only increase;
//   - queue depths stay within their bounds;
//   - a cycle with the mesh thread published its surfaces from it, and only then;
//   - memory is flat: resident memory (with no pipeline alive and free heap
//     returned to the system) grows less than 5 % from the end of the second
//     cycle (warm-up) to the end;
//   - no deadlock: a watchdog that sees a stage make no progress for 3 s
//     while its work keeps coming names that stage, prints every stage's
//     counters and ends the process with exit 1 (a stuck thread cannot be joined).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace arfluid::live {

struct StressOptions {
  double duration_s = 20;
  std::uint64_t seed = 1;
  int width = 640, height = 480;
  std::string scene;  // scene file (the paper's tank)
  std::string hang_stage;  // checks the watchdog: this stage (capture, pose, sim, render) hangs 1 s into a 6 s cycle
  std::function<bool()> stop;  // polled as it runs: true ends the cycle in hand (stopped and checked as any) and the run
};

struct StressResult {
  int cycles = 0;
  std::uint64_t source_frames = 0, rendered = 0, dropped = 0, unaccounted = 0;
  std::uint64_t stalls = 0, source_pauses = 0, slow_renders = 0;
  std::uint64_t order_violations = 0, depth_violations = 0;
  std::uint64_t sim_steps = 0, sim_late = 0, sim_skipped = 0;
  long rss_warm_kib = 0, rss_end_kib = 0;
  std::vector<std::string> failures;  // empty: every invariant held
  bool passed() const { return failures.empty(); }
};

// Runs the stress; `log` gets one line per cycle and the figures.
StressResult run_stress(const StressOptions& options, const std::function<void(const std::string&)>& log);

}  // namespace arfluid::live
