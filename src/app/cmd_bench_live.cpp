// `arfluid bench live`: the live application in real time on the synthetic
// camera (CPU simulation, offscreen, every frame read back as a window would
// show it), measured as a user would see it: frames rendered per second, the
// share of simulation steps on time, capture-to-render latency and drops.
//
//   arfluid bench live [--duration S] [--width W --height H] [--fps F] [--scene F]...
//
// With no --scene it runs the three loads one after the other: the
// paper's tank (~800 particles) at 640x480, the same at 1280x720, and ~10 000
// particles at 640x480. Each prints one line; the machine and load come first.
// SIGINT/SIGTERM stop it at once: the load in hand gets its line over the time
// measured so far (none in its warm-up second), the exit is 128 + the signal.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/stop_signal.hpp"
#include "live/thread_budget.hpp"
#include "capture/synthetic_camera.hpp"
#include "live/live_pipeline.hpp"
#include "runtime/errors.hpp"
#include "runtime/machine.hpp"
#include "runtime/trace.hpp"
#include "sim/scene_file.hpp"

namespace arfluid::app {

namespace {

struct BenchLiveOptions {
  bool compare_trace = false;
  bool favour_sim = true;
  int rounds = 3;
  double duration_s = 10;
  double fps = 30;
  int width = 0, height = 0, sim_threads = 1;
  std::vector<std::string> scenes;
};

// Reads every frame back (as a window's present would wait for it), keeps nothing.
class DiscardFrames final : public live::FrameSink {
 public:
  void on_frame(const live::FrameRecord&, const cv::Mat&, const cv::Mat*) override {}
};

struct Load {
  std::string scene;
  int width, height;
};

// Capture-to-render latency of one run (after warm-up), and what it printed.
struct LoadResult {
  LatencyHistogram::Snapshot latency;
  bool measured = true;  // false: stopped in the warm-up, nothing printed
};

// Sleeps `ns`, or less when a stop is asked for; true when it slept it all.
bool sleep_unless_stopped(std::int64_t ns) {
  const std::int64_t end = now_ns() + ns;
  while (!stop_requested()) {
    const std::int64_t left = end - now_ns();
    if (left <= 0) return true;
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<std::int64_t>(left, 20'000'000)));
  }
  return false;
}

LoadResult run_load(const BenchLiveOptions& o, const Load& load, bool trace = false) {
  const capture::CameraCalibration calib = capture::synthetic_calibration(load.width, load.height);
  live::LiveOptions lo;
  lo.calib = calib;
  lo.markers = capture::default_marker_layout();
  lo.scene = sim::load_scene(load.scene);
  lo.scene_name = load.scene;
  lo.realtime = true;
  lo.sim_threads = o.sim_threads;
  Tracer tracer;
  if (trace) lo.tracer = &tracer;
  capture::SyntheticOptions so;
  so.fps = o.fps;
  so.frames = std::llround((o.duration_s + 1.0) * o.fps);
  auto source = std::make_unique<capture::SyntheticCamera>(calib, lo.markers,
                                                           capture::SyntheticScript::preset("default", "bench"), so);
  DiscardFrames sink;
  live::LivePipeline pipeline(std::move(source), std::move(lo), &sink);
  pipeline.start();
  if (o.favour_sim) live::favour_simulation(pipeline.sim_thread_id());
  // One second of warm-up (first frames fault in buffers, the filters settle), then the measured window.
  if (!sleep_unless_stopped(1'000'000'000)) {
    pipeline.stop();
    pipeline.rethrow_if_failed();
    return {{}, false};
  }
  const live::LiveReport a = pipeline.report();
  const std::int64_t cpu0 = process_cpu_ns();
  const bool whole = sleep_unless_stopped(s_to_ns(o.duration_s));
  const live::LiveReport b = pipeline.report();
  const std::int64_t cpu1 = process_cpu_ns();
  pipeline.stop();
  pipeline.rethrow_if_failed();

  const double dt = ns_to_s(b.t_ns - a.t_ns);
  char cut[48] = "";
  if (!whole) std::snprintf(cut, sizeof cut, " (stopped: %.1f s measured)", dt);
  const auto lat = b.grab_to_render - a.grab_to_render;
  const std::uint64_t steps = b.sim_steps - a.sim_steps, late = b.sim_late - a.sim_late,
                      skipped = b.sim_skipped - a.sim_skipped;
  const double on_time = steps + skipped > 0 ? 100.0 * static_cast<double>(steps - std::min(steps, late)) /
                                                   static_cast<double>(steps + skipped)
                                             : 0.0;
  std::printf(
      "%-28s %4dx%-4d %6zu particles | rendered %5.2f/s of %.0f | sim %6.1f steps/s, on time %6.2f%% (late %llu, "
      "skipped %llu) | capture->render p50 %5.1f ms p99 %5.1f ms | dropped %llu | CPU %.2f cores%s\n",
      (load.scene.substr(load.scene.find_last_of('/') + 1) + (trace ? " +trace" : "")).c_str(), load.width, load.height,
      b.particles, static_cast<double>(b.rendered - a.rendered) / dt, o.fps,
      static_cast<double>(steps) / dt, on_time, static_cast<unsigned long long>(late),
      static_cast<unsigned long long>(skipped), static_cast<double>(lat.quantile(0.5)) * 1e-6,
      static_cast<double>(lat.quantile(0.99)) * 1e-6,
      static_cast<unsigned long long>(b.camera_dropped - a.camera_dropped + b.dropped_capture_pose -
                                      a.dropped_capture_pose + b.dropped_pose_render - a.dropped_pose_render),
      static_cast<double>(cpu1 - cpu0) / static_cast<double>(b.t_ns - a.t_ns),
      cut);
  std::fflush(stdout);
  return {lat, true};
}

// Tracing's cost: the paper's tank at 640x480 with tracing off and on, in
// alternating rounds (so a change of load on the machine hits both alike).
void compare_trace(const BenchLiveOptions& o, const Load& load) {
  std::vector<double> off, on;
  for (int i = 0; i < o.rounds && !stop_requested(); ++i) {
    const LoadResult a = run_load(o, load, false);
    if (stop_requested()) break;  // a round is both halves, whole
    const LoadResult b = run_load(o, load, true);
    if (stop_requested()) break;
    off.push_back(static_cast<double>(a.latency.quantile(0.5)) * 1e-6);
    on.push_back(static_cast<double>(b.latency.quantile(0.5)) * 1e-6);
  }
  const int rounds = static_cast<int>(off.size());
  if (rounds == 0) return;
  double sum_off = 0, sum_on = 0;
  for (int i = 0; i < rounds; ++i) {
    sum_off += off[static_cast<std::size_t>(i)];
    sum_on += on[static_cast<std::size_t>(i)];
  }
  std::printf("tracing: capture->render p50 over %d rounds: off %.2f ms, on %.2f ms (mean of the rounds' p50s): "
              "%+.1f %% with tracing (target under +2 %%)\n",
              rounds, sum_off / rounds, sum_on / rounds, 100.0 * (sum_on - sum_off) / sum_off);
}

int run_bench_live(const BenchLiveOptions& o) {
  if (o.compare_trace && o.scenes.size() > 1)
    throw InputError("--scene", "--compare-trace measures one load; give one --scene (or none: the paper's tank)");
  live::apply_thread_budget();
  std::vector<Load> loads;
  const std::string scenes = ARFLUID_SOURCE_DIR "/calib/scenes/";
  if (o.scenes.empty()) {
    loads = {{scenes + "tank_ball.yaml", 640, 480}, {scenes + "tank_ball.yaml", 1280, 720},
             {scenes + "tank_ball_10k.yaml", 640, 480}};
  } else {
    for (const std::string& s : o.scenes) loads.push_back({s, 640, 480});
  }
  for (Load& l : loads) {
    if (o.width > 0) l.width = o.width;
    if (o.height > 0) l.height = o.height;
    sim::load_scene(l.scene);  // a bad scene named before the header and any work
  }
  std::printf("arfluid bench live: %s, load %.2f, %u hardware threads; synthetic camera %.0f fps, real time, "
              "CPU simulation (%d thread%s), offscreen, %.0f s measured after 1 s\n",
              cpu_model().c_str(), load_average(), std::thread::hardware_concurrency(), o.fps, o.sim_threads,
              o.sim_threads == 1 ? "" : "s", o.duration_s);
  std::fflush(stdout);
  const StopPolling polling;
  if (o.compare_trace) {
    compare_trace(o, loads.front());
    if (stop_requested()) return report_stopped("bench live", "the whole rounds above (a round cut short is left out)");
    return 0;
  }
  size_t done = 0;
  for (const Load& l : loads) {
    if (stop_requested()) break;
    if (run_load(o, l).measured) ++done;
  }
  if (stop_requested())
    return report_stopped("bench live", std::to_string(done) + " of " + std::to_string(loads.size()) + " loads");
  return 0;
}

}  // namespace

void register_bench_live(CLI::App& bench, CommandFn& run) {
  auto o = std::make_shared<BenchLiveOptions>();
  CLI::App* cmd = bench.add_subcommand("live", "The live app in real time on the synthetic camera: fps, sim on time, latency");
  cmd->add_option("--duration", o->duration_s, "Seconds measured per load (after 1 s of warm-up)")->capture_default_str()
      ->check(real_in(0, 3600, true));
  cmd->add_option("--fps", o->fps, "Synthetic camera rate")->capture_default_str()->check(real_in(0, 240, true));
  cmd->add_option("--width", o->width, "Frame width (default: each load's)")->check(integer_in(64, 8192));
  cmd->add_option("--height", o->height, "Frame height (default: each load's)")->check(integer_in(64, 8192));
  cmd->add_option("--sim-threads", o->sim_threads, "Threads of the simulation's team")->capture_default_str()
      ->check(integer_in(1, 64));
  cmd->add_option("--scene", o->scenes, "Scene file(s) to run instead of the three standard loads")
      ->check(non_empty_path());
  cmd->add_flag("!--no-favour-sim", o->favour_sim, "Leave every thread at the same priority (see src/live/thread_budget.hpp)");
  CLI::Option* compare = cmd->add_flag("--compare-trace", o->compare_trace,
                                      "Tracing's cost: the first load with tracing off and on, alternating");
  cmd->add_option("--rounds", o->rounds, "With --compare-trace: rounds of off/on")->capture_default_str()
      ->check(integer_in(1, 1000))
      ->needs(compare);
  cmd->callback([o, &run] { run = [o] { return run_bench_live(*o); }; });
}

}  // namespace arfluid::app
