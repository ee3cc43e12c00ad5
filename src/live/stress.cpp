#include "live/stress.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>

#include <malloc.h>
#include <thread>

#include "capture/synthetic_camera.hpp"
#include "live/live_pipeline.hpp"
#include "sim/scene_file.hpp"

namespace arfluid::live {

namespace {

constexpr std::int64_t kWatchdogNs = 3'000'000'000;
constexpr std::int64_t kStopGuardNs = 10'000'000'000;  // four stages, each drained for at most 1 s, then discarded

long rss_kib() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return 0;
}

void sleep_ms(double ms) { std::this_thread::sleep_for(std::chrono::microseconds(static_cast<std::int64_t>(ms * 1e3))); }

// The synthetic camera, but it stops now and then and comes back (frames it
// owes then arrive as a burst, since a real-time run shows each at its media time).
class StoppingSource final : public capture::FrameSource {
 public:
  StoppingSource(std::unique_ptr<capture::FrameSource> inner, std::uint64_t seed, std::atomic<std::uint64_t>& pauses)
      : inner_(std::move(inner)), rng_(seed), pauses_(pauses) {}
  std::optional<capture::StampedFrame> grab() override {
    if (std::uniform_int_distribution<int>(0, 89)(rng_) == 0) {
      pauses_.fetch_add(1, std::memory_order_relaxed);
      sleep_ms(std::uniform_real_distribution<double>(200, 600)(rng_));
    }
    auto f = inner_->grab();
    if (f) grabbed_.fetch_add(1, std::memory_order_relaxed);
    return f;
  }
  std::string name() const override { return "stopping " + inner_->name(); }
  cv::Size frame_size() const override { return inner_->frame_size(); }
  double fps() const override { return inner_->fps(); }
  std::uint64_t grabbed() const { return grabbed_.load(std::memory_order_relaxed); }

 private:
  std::unique_ptr<capture::FrameSource> inner_;
  std::mt19937_64 rng_;
  std::atomic<std::uint64_t>& pauses_;
  std::atomic<std::uint64_t> grabbed_{0};
};

// A stage's unit of work stalls now and then; each hook runs on its own stage's thread.
template <class Id>
std::function<void(Id)> stalls(std::uint64_t seed, std::atomic<std::uint64_t>& count) {
  auto rng = std::make_shared<std::mt19937_64>(seed);
  return [rng, &count](Id) {
    if (std::uniform_int_distribution<int>(0, 39)(*rng) != 0) return;
    count.fetch_add(1, std::memory_order_relaxed);
    sleep_ms(std::uniform_real_distribution<double>(5, 80)(*rng));
  };
}

class OrderCheck final : public FrameSink {
 public:
  bool wants_image() const override { return true; }
  void on_frame(const FrameRecord& r, const cv::Mat&, const cv::Mat*) override {
    if (r.frame_id <= last_) violations.fetch_add(1, std::memory_order_relaxed);
    last_ = r.frame_id;
  }
  std::atomic<std::uint64_t> violations{0};

 private:
  FrameId last_ = kNoFrame;
};

// Each stage's own progress: what it has done so far. A stage is stuck when
// its figure stops moving while its work keeps coming (the stress source never
// ends; the sim's grid never stops; pose and render have input while the
// stage before them moves).
struct StageProgress {
  const char* name;
  std::uint64_t done;
  std::uint64_t fed;  // what the stage before it handed on (0 for sources)
};

std::array<StageProgress, 4> stage_progress(const LiveReport& r) {
  return {{{"capture", r.capture.out + r.capture.dropped + r.camera_dropped, 0},
           {"pose", r.pose.in, r.capture.out},
           {"sim", r.sim_steps, 0},
           {"render", r.render.in, r.pose.out}}};
}

std::string counters_dump(const LiveReport& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "capture out %llu dropped %llu | pose in %llu out %llu | sim in %llu out %llu steps %llu | render in %llu "
                "out %llu | queues %zu/%zu %zu/%zu %zu/%zu",
                static_cast<unsigned long long>(r.capture.out), static_cast<unsigned long long>(r.capture.dropped),
                static_cast<unsigned long long>(r.pose.in), static_cast<unsigned long long>(r.pose.out),
                static_cast<unsigned long long>(r.sim.in), static_cast<unsigned long long>(r.sim.out),
                static_cast<unsigned long long>(r.sim_steps), static_cast<unsigned long long>(r.render.in),
                static_cast<unsigned long long>(r.render.out), r.depth_frames, r.bound_frames, r.depth_render,
                r.bound_render, r.depth_samples, r.bound_samples);
  return buf;
}

}  // namespace

StressResult run_stress(const StressOptions& o, const std::function<void(const std::string&)>& log) {
  StressResult res;
  std::mt19937_64 plan(o.seed);
  const capture::CameraCalibration calib = capture::synthetic_calibration(o.width, o.height);
  const sim::SceneDesc scene = sim::load_scene(o.scene);
  std::atomic<std::uint64_t> stalls_n{0}, pauses_n{0}, slow_n{0};
  const std::int64_t end_ns = now_ns() + s_to_ns(o.duration_s);
  const char* presets[] = {"default", "fast", "hidden"};

  const auto stopped_early = [&o] { return o.stop && o.stop(); };
  while (now_ns() < end_ns && res.failures.empty() && !stopped_early()) {
    ++res.cycles;
    double cycle_s = std::uniform_real_distribution<double>(2.0, 4.0)(plan);
    if (!o.hang_stage.empty()) cycle_s = 6.0;  // long enough for the watchdog to see the hang
    capture::SyntheticOptions so;
    so.frames = -1;
    so.seed = plan();
    auto source = std::make_unique<StoppingSource>(
        std::make_unique<capture::SyntheticCamera>(calib, capture::default_marker_layout(),
                                                   capture::SyntheticScript::preset(presets[res.cycles % 3], "stress"), so),
        plan(), pauses_n);
    StoppingSource* src = source.get();

    LiveOptions lo;
    lo.calib = calib;
    lo.markers = capture::default_marker_layout();
    lo.scene = scene;
    lo.scene_name = o.scene;
    lo.realtime = true;
    // Every other cycle builds the surface on the mesh thread (live_pipeline.hpp).
    const bool mesh_thread = res.cycles % 2 == 0;
    lo.mesh_thread = mesh_thread ? LiveOptions::MeshThread::kOn : LiveOptions::MeshThread::kOff;
    // The renderer is slower than the camera for one second of the cycle.
    const std::int64_t slow_from_ns = now_ns() + s_to_ns(std::uniform_real_distribution<double>(0.3, cycle_s - 1.0)(plan));
    auto render_stall = stalls<FrameId>(plan(), stalls_n);
    lo.hooks.render = [render_stall, slow_from_ns, &slow_n](FrameId id) {
      const std::int64_t t = now_ns();
      if (t >= slow_from_ns && t < slow_from_ns + 1'000'000'000) {
        slow_n.fetch_add(1, std::memory_order_relaxed);
        sleep_ms(50);
      }
      render_stall(id);
    };
    lo.hooks.capture = stalls<FrameId>(plan(), stalls_n);
    lo.hooks.pose = stalls<FrameId>(plan(), stalls_n);
    lo.hooks.sim = stalls<std::int64_t>(plan(), stalls_n);
    lo.hooks.mesh = stalls<FrameId>(plan(), stalls_n);
    // The watchdog's own check: one stage stops returning after a second.
    const std::int64_t hang_at_ns = now_ns() + 1'000'000'000;  // before the 3 s watchdog can see it in a 6 s cycle
    auto hang = [hang_at_ns] {
      if (now_ns() > hang_at_ns) std::this_thread::sleep_for(std::chrono::hours(1));
    };
    if (o.hang_stage == "capture") lo.hooks.capture = [hang](FrameId) { hang(); };
    if (o.hang_stage == "pose") lo.hooks.pose = [hang](FrameId) { hang(); };
    if (o.hang_stage == "sim") lo.hooks.sim = [hang](std::int64_t) { hang(); };
    if (o.hang_stage == "render") lo.hooks.render = [hang](FrameId) { hang(); };

    OrderCheck order;
    auto owned = std::make_unique<LivePipeline>(std::move(source), std::move(lo), &order);
    LivePipeline& pipeline = *owned;
    pipeline.start();
    const std::int64_t cycle_end = std::min(end_ns, now_ns() + s_to_ns(cycle_s));
    // Watchdog: when each stage last moved, and what it had been fed then.
    std::array<StageProgress, 4> seen = stage_progress(pipeline.report());
    std::array<std::int64_t, 4> moved_ns;
    moved_ns.fill(now_ns());
    while (now_ns() < cycle_end && !pipeline.failed() && !stopped_early()) {
      sleep_ms(5);
      const LiveReport r = pipeline.report();
      if (r.depth_frames > r.bound_frames || r.depth_render > r.bound_render || r.depth_samples > r.bound_samples)
        ++res.depth_violations;
      const std::array<StageProgress, 4> now = stage_progress(r);
      for (std::size_t i = 0; i < now.size(); ++i) {
        const bool fed = now[i].fed != seen[i].fed || i == 0 || i == 2;  // sources and the sim always have work
        if (now[i].done != seen[i].done || !fed) {
          moved_ns[i] = r.t_ns;
          seen[i] = now[i];
        } else if (r.t_ns - moved_ns[i] > kWatchdogNs) {
          const std::string stuck = now[i].name;
          res.failures.push_back("deadlock: stage '" + stuck + "' made no progress for 3 s; " + counters_dump(r));
          log("stress: watchdog: stage '" + stuck + "' made no progress for 3 s while work kept coming; " +
              counters_dump(r));
          log("stress: FAIL: stage '" + stuck + "' stuck");
          // A stage that never returns cannot be joined: leave without waiting.
          std::fflush(stdout);
          std::_Exit(1);
        }
      }
    }
    // Stopping asks, wakes and joins every stage; a stage that never returns
    // would block it forever, so a guard ends the run if it takes too long.
    std::atomic<bool> stopped{false};
    std::thread guard([&stopped, &log] {
      const std::int64_t give_up = now_ns() + kStopGuardNs;
      while (!stopped.load() && now_ns() < give_up) sleep_ms(10);
      if (stopped.load()) return;
      log("stress: FAIL: the pipeline did not stop within 10 s: a stage never returned");
      std::fflush(stdout);
      std::_Exit(1);
    });
    pipeline.stop();
    stopped = true;
    guard.join();
    if (pipeline.failed()) {
      try {
        pipeline.rethrow_if_failed();
      } catch (const std::exception& e) {
        res.failures.push_back(std::string("a stage failed: ") + e.what());
      }
    }
    const LiveReport r = pipeline.report();
    const std::uint64_t dropped = r.camera_dropped + r.dropped_capture_pose + r.dropped_pose_render;
    const std::uint64_t given = src->grabbed();  // read before the pipeline (and the source) go
    const std::uint64_t accounted = r.rendered + dropped;
    const std::uint64_t missing = given > accounted ? given - accounted : accounted - given;
    res.source_frames += given;
    res.rendered += r.rendered;
    res.dropped += dropped;
    res.unaccounted += missing;
    res.order_violations += order.violations.load();
    res.sim_steps += r.sim_steps;
    res.sim_late += r.sim_late;
    res.sim_skipped += r.sim_skipped;
    if (missing != 0)
      res.failures.push_back("cycle " + std::to_string(res.cycles) + ": " + std::to_string(missing) +
                             " frames neither rendered nor counted as dropped");
    if (order.violations.load() != 0) res.failures.push_back("cycle " + std::to_string(res.cycles) + ": frame order broken");
    if (r.mesh_thread != mesh_thread || (mesh_thread && (r.mesh.out == 0 || r.meshes != r.mesh.out)))
      res.failures.push_back("cycle " + std::to_string(res.cycles) + ": the mesh thread " +
                             (mesh_thread ? "published " + std::to_string(r.mesh.out) + " of " + std::to_string(r.meshes) + " surfaces"
                                          : "ran though it was off"));
    // Memory is compared between cycles with no pipeline alive, after glibc has
    // handed back what its per-thread arenas keep free (each cycle's threads
    // get arenas of their own; without the trim RSS shows arena retention, not
    // live memory). Warm-up is two cycles: the second still fills caches
    // (OpenCV's, the Vulkan driver's) that the first did not reach.
    owned.reset();
    malloc_trim(0);
    const long rss_now = rss_kib();
    if (res.cycles <= 2) res.rss_warm_kib = rss_now;
    char line[320];
    std::snprintf(line, sizeof line,
                  "cycle %d (%.1f s, %s, mesh %s): source %llu frames, rendered %llu, dropped %llu (camera %llu, capture->pose "
                  "%llu, pose->render %llu), unaccounted %llu; sim %llu steps, late %llu, skipped %llu; RSS after %ld KiB",
                  res.cycles, cycle_s, presets[res.cycles % 3], mesh_thread ? "on its thread" : "in the step",
                  static_cast<unsigned long long>(given),
                  static_cast<unsigned long long>(r.rendered), static_cast<unsigned long long>(dropped),
                  static_cast<unsigned long long>(r.camera_dropped),
                  static_cast<unsigned long long>(r.dropped_capture_pose),
                  static_cast<unsigned long long>(r.dropped_pose_render), static_cast<unsigned long long>(missing),
                  static_cast<unsigned long long>(r.sim_steps), static_cast<unsigned long long>(r.sim_late),
                  static_cast<unsigned long long>(r.sim_skipped), rss_now);
    log(line);
  }
  malloc_trim(0);
  res.rss_end_kib = rss_kib();
  res.stalls = stalls_n.load();
  res.source_pauses = pauses_n.load();
  res.slow_renders = slow_n.load();
  if (res.depth_violations != 0) res.failures.push_back("a queue held more than its bound");
  if (res.cycles >= 3 && res.rss_end_kib > res.rss_warm_kib * 105 / 100) {
    res.failures.push_back("memory grew " + std::to_string(res.rss_end_kib - res.rss_warm_kib) + " KiB (" +
                           std::to_string(100.0 * static_cast<double>(res.rss_end_kib - res.rss_warm_kib) /
                                          static_cast<double>(res.rss_warm_kib)) +
                           " %) after the first two cycles");
  }
  return res;
}

}  // namespace arfluid::live
