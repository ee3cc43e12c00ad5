// `arfluid demo` (and `arfluid` with no arguments): the pipeline runtime's demo.
//
//   arfluid demo [--duration S] [--fps F] [--sim-rate HZ] [--trace F.json]
//
// Runs the synthetic camera through the four real stage threads (capture ->
// pose -> sim at a fixed rate -> render; runtime/bench/synthetic_pipeline.hpp),
// prints per-stage rates, grab-to-render latency (p50/p99) and drop counts once
// a second and a summary at the end. --duration 0 runs until Ctrl-C (exit 0);
// Ctrl-C always stops cleanly (the summary and the trace are still written),
// and before a --duration is over it exits 128 + the signal, saying how far it got.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/printed_numbers.hpp"
#include "app/stop_signal.hpp"
#include "runtime/bench/synthetic_pipeline.hpp"
#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"

namespace arfluid::app {

namespace {

struct DemoArgs {
  double duration_s = 5.0;
  double fps = 30.0;
  double sim_rate_hz = 120.0;
  std::string trace;
};

void check_args(const DemoArgs& a) {
  if (!a.trace.empty()) check_output_path(a.trace, "the trace (--trace)");
}

double rate(std::uint64_t n, std::int64_t dt_ns) { return dt_ns > 0 ? static_cast<double>(n) / ns_to_s(dt_ns) : 0.0; }

void print_interval(const demo::DemoReport& now, const demo::DemoReport& before, std::int64_t start_ns) {
  const std::int64_t dt = now.t_ns - before.t_ns;
  const auto lat = now.grab_to_render - before.grab_to_render;
  std::printf(
      "t=%5.1fs  capture %5.1f/s  pose %5.1f/s  sim %6.1f/s  render %5.1f/s | grab->render p50 %6.2f ms  p99 %6.2f ms"
      " | dropped: camera %llu  frames %llu  render %llu | sim late %llu  skipped %llu\n",
      ns_to_s(now.t_ns - start_ns), rate(now.capture.out - before.capture.out, dt),
      rate(now.pose.out - before.pose.out, dt), rate(now.sim.out - before.sim.out, dt),
      rate(now.render.out - before.render.out, dt), ms(lat.quantile(0.5)), ms(lat.quantile(0.99)),
      static_cast<unsigned long long>(now.camera_dropped - before.camera_dropped),
      static_cast<unsigned long long>(now.frames_evicted - before.frames_evicted + now.pose.dropped - before.pose.dropped),
      static_cast<unsigned long long>(now.render_evicted - before.render_evicted + now.render.dropped - before.render.dropped),
      static_cast<unsigned long long>(now.sim_late - before.sim_late),
      static_cast<unsigned long long>(now.sim_skipped - before.sim_skipped));
  std::fflush(stdout);
}

void print_summary(const demo::DemoReport& r, std::int64_t start_ns, std::int64_t stop_ns) {
  const std::int64_t run = stop_ns - start_ns;
  auto busy = [&](const StageCounters& c) { return run > 0 ? 100.0 * static_cast<double>(c.busy_ns) / static_cast<double>(run) : 0.0; };
  std::printf(
      "summary: %.2f s; frames captured %llu, rendered %llu; sim steps %llu (%.1f/s)\n"
      "  grab->render latency: p50 %.2f ms, p99 %.2f ms over %llu frames\n"
      "  dropped: camera %llu, capture->pose %llu, pose->render %llu; poses unused by the sim %llu;"
      " meshes superseded before render %llu; sim late %llu, skipped %llu\n"
      "  busy: capture %.1f%%, pose %.1f%%, sim %.1f%%, render %.1f%% of one core\n",
      ns_to_s(run), static_cast<unsigned long long>(r.capture.out), static_cast<unsigned long long>(r.render.out),
      static_cast<unsigned long long>(r.sim.out), rate(r.sim.out, run), ms(r.grab_to_render.quantile(0.5)),
      ms(r.grab_to_render.quantile(0.99)), static_cast<unsigned long long>(r.grab_to_render.total),
      static_cast<unsigned long long>(r.camera_dropped),
      static_cast<unsigned long long>(r.frames_evicted + r.pose.dropped),
      static_cast<unsigned long long>(r.render_evicted + r.render.dropped),
      static_cast<unsigned long long>(r.poses_overwritten), static_cast<unsigned long long>(r.meshes_overwritten),
      static_cast<unsigned long long>(r.sim_late), static_cast<unsigned long long>(r.sim_skipped), busy(r.capture),
      busy(r.pose), busy(r.sim), busy(r.render));
}

int run_demo(const DemoArgs& a) {
  check_args(a);
  Tracer tracer;
  demo::DemoOptions o;
  o.fps = a.fps;
  o.sim_rate_hz = a.sim_rate_hz;
  o.tracer = a.trace.empty() ? nullptr : &tracer;
  demo::SyntheticPipeline pipeline(o);

  std::printf("arfluid bench pipeline: synthetic %dx%d camera at %.1f fps -> pose -> sim at %.1f Hz -> render, %s\n", o.width,
              o.height, o.fps, o.sim_rate_hz,
              a.duration_s > 0 ? (number(a.duration_s) + " s").c_str() : "until Ctrl-C");
  const StopPolling polling;

  pipeline.start();
  const std::int64_t start_ns = now_ns();
  const std::int64_t end_ns = a.duration_s > 0 ? start_ns + s_to_ns(a.duration_s) : INT64_MAX;
  demo::DemoReport last = pipeline.report();
  std::int64_t next_print = start_ns + 1'000'000'000;
  while (!stop_requested() && !pipeline.failed()) {
    const std::int64_t now = now_ns();
    if (now >= end_ns) break;
    if (now >= next_print) {
      const demo::DemoReport r = pipeline.report();
      print_interval(r, last, start_ns);
      last = r;
      next_print += 1'000'000'000;
    }
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::min({next_print, end_ns}) - now));
  }
  pipeline.stop();
  const std::int64_t stop_ns = now_ns();
  pipeline.rethrow_if_failed();

  const demo::DemoReport r = pipeline.report();
  if (r.t_ns - last.t_ns > 100'000'000) print_interval(r, last, start_ns);
  print_summary(r, start_ns, stop_ns);
  if (!a.trace.empty()) {
    tracer.write_chrome_json(a.trace);
    std::printf("trace: %s (%llu events overwritten)\n", a.trace.c_str(),
                static_cast<unsigned long long>(tracer.overwritten()));
  }
  if (stop_requested() && a.duration_s > 0) {
    char how_far[64];
    std::snprintf(how_far, sizeof how_far, "%.1f s of %s s", ns_to_s(stop_ns - start_ns), number(a.duration_s).c_str());
    return report_stopped("bench pipeline", how_far);
  }
  return 0;
}

}  // namespace

void register_bench_pipeline(CLI::App& bench, CommandFn& run) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = bench.add_subcommand("pipeline", "The runtime alone: stand-in work through four stage threads");
  cmd->add_option("--duration", args->duration_s, "Seconds to run; 0 runs until Ctrl-C")->capture_default_str()
      ->check(real_in(0, 1e7));
  cmd->add_option("--fps", args->fps, "Synthetic camera frame rate")->capture_default_str()
      ->check(real_in(0, 1000, true));
  cmd->add_option("--sim-rate", args->sim_rate_hz, "Fixed simulation rate, steps per second")->capture_default_str()
      ->check(real_in(0, 10000, true));
  cmd->add_option("--trace", args->trace, "Write a Chrome Trace Event JSON file (chrome://tracing, Perfetto)")
      ->check(non_empty_path());
  cmd->callback([args, &run] { run = [args] { return run_demo(*args); }; });
}

}  // namespace arfluid::app
