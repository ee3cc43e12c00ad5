// `arfluid stress`: the real pipeline under injected faults, its invariants
// checked as it runs (src/live/stress.hpp says which). Prints a line per
// start/stop cycle, the figures, and last a one-line verdict; exit 0 only when
// every invariant held, 1 otherwise. SIGINT/SIGTERM stop it after the cycle in
// hand is stopped and checked: the figures so far are printed and the exit is
// 128 + the signal (the verdict covers the cycles run).
//
//   arfluid stress [--duration S] [--seed N] [--width W --height H] [--scene F]
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/stop_signal.hpp"
#include "live/thread_budget.hpp"
#include "live/stress.hpp"
#include "runtime/errors.hpp"
#include "sim/scene_file.hpp"

namespace arfluid::app {

namespace {

int run_stress_command(live::StressOptions o) {
  sim::load_scene(o.scene);  // a bad scene named before the header and any work
  live::apply_thread_budget();
  const StopPolling polling;
  o.stop = stop_requested;
  const auto start = std::chrono::steady_clock::now();
  std::printf("arfluid stress: %.0f s of start/stop cycles, seed %llu, synthetic %dx%d in real time, CPU simulation, "
              "offscreen; stalls in every stage, a source that stops and restarts, a slow renderer\n",
              o.duration_s, static_cast<unsigned long long>(o.seed), o.width, o.height);
  std::fflush(stdout);
  const live::StressResult r = live::run_stress(o, [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  });
  std::printf("figures: %d cycles; source %llu frames, rendered %llu, dropped %llu (all at named queues), unaccounted %llu;"
              " frame order broken %llu times; queue bound exceeded %llu times; injected %llu stage stalls, %llu source "
              "stops, %llu slow renders; sim %llu steps (late %llu, skipped %llu); RSS %ld KiB after warm-up (two cycles), %ld "
              "KiB at the end\n",
              r.cycles, static_cast<unsigned long long>(r.source_frames), static_cast<unsigned long long>(r.rendered),
              static_cast<unsigned long long>(r.dropped), static_cast<unsigned long long>(r.unaccounted),
              static_cast<unsigned long long>(r.order_violations), static_cast<unsigned long long>(r.depth_violations),
              static_cast<unsigned long long>(r.stalls), static_cast<unsigned long long>(r.source_pauses),
              static_cast<unsigned long long>(r.slow_renders), static_cast<unsigned long long>(r.sim_steps),
              static_cast<unsigned long long>(r.sim_late), static_cast<unsigned long long>(r.sim_skipped),
              r.rss_warm_kib, r.rss_end_kib);
  for (const std::string& f : r.failures) std::printf("failed: %s\n", f.c_str());
  if (stop_requested()) {
    std::printf("stress: %s over the %d cycles run\n", r.passed() ? "every invariant held" : "FAIL", r.cycles);
    char how_far[96];
    std::snprintf(how_far, sizeof how_far, "%d cycles, %.1f s of %.0f s",
                  r.cycles, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), o.duration_s);
    return report_stopped("stress", how_far);
  }
  if (r.passed()) {
    std::printf("stress: PASS: every invariant held over %d cycles (%llu frames)\n", r.cycles,
                static_cast<unsigned long long>(r.source_frames));
    return 0;
  }
  std::printf("stress: FAIL: %s\n", r.failures.front().c_str());
  return 1;
}

}  // namespace

void register_stress(CLI::App& app, CommandFn& run) {
  auto o = std::make_shared<live::StressOptions>();
  o->scene = ARFLUID_SOURCE_DIR "/calib/scenes/tank_ball.yaml";
  CLI::App* cmd = app.add_subcommand("stress", "The real pipeline under injected faults; exit 0 only when every invariant held");
  cmd->add_option("--duration", o->duration_s, "Seconds of start/stop cycles")->capture_default_str()
      ->check(real_in(0, 86400, true));
  cmd->add_option("--seed", o->seed, "Seed of the fault plan")->capture_default_str()
      ->check(integer_in(0, INT64_MAX));
  cmd->add_option("--width", o->width, "Synthetic frame width")->capture_default_str()->check(integer_in(64, 4096));
  cmd->add_option("--height", o->height, "Synthetic frame height")->capture_default_str()->check(integer_in(64, 4096));
  cmd->add_option("--scene", o->scene, "Scene file")->capture_default_str()->check(non_empty_path());
  cmd->add_option("--hang-stage", o->hang_stage, "Check the watchdog: make this stage hang after 1 s")
      ->check(CLI::IsMember({"capture", "pose", "sim", "render"}));
  cmd->callback([o, &run] { run = [o] { return run_stress_command(*o); }; });
}

}  // namespace arfluid::app
