#include "live/stress.hpp"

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

std::uint64_t progress(const LiveReport& r) {
  return r.capture.out + r.pose.in + r.sim.out + r.sim_steps + r.render.in + r.render.out;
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

// The stage that stopped moving, judged by its own counters between two reports.
std::string stuck_stage(const LiveReport& a, const LiveReport& b) {
  if (b.capture.out == a.capture.out && b.capture.dropped == a.capture.dropped) return "capture";
  if (b.pose.in == a.pose.in) return "pose";
  if (b.sim_steps == a.sim_steps && b.sim.in == a.sim.in) return "sim";
  return "render";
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

  while (now_ns() < end_ns && res.failures.empty()) {
    ++res.cycles;
    const double cycle_s = std::uniform_real_distribution<double>(2.0, 4.0)(plan);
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

    OrderCheck order;
    auto owned = std::make_unique<LivePipeline>(std::move(source), std::move(lo), &order);
    LivePipeline& pipeline = *owned;
    pipeline.start();
    const std::int64_t cycle_end = std::min(end_ns, now_ns() + s_to_ns(cycle_s));
    LiveReport last = pipeline.report();
    std::int64_t last_progress_ns = now_ns();
    while (now_ns() < cycle_end && !pipeline.failed()) {
      sleep_ms(5);
      const LiveReport r = pipeline.report();
      if (r.depth_frames > r.bound_frames || r.depth_render > r.bound_render || r.depth_samples > r.bound_samples)
        ++res.depth_violations;
      if (progress(r) != progress(last)) {
        last = r;
        last_progress_ns = r.t_ns;
      } else if (r.t_ns - last_progress_ns > kWatchdogNs) {
        const std::string stuck = stuck_stage(last, r);
        res.failures.push_back("deadlock: no progress for 3 s, stuck in stage '" + stuck + "'; " + counters_dump(r));
        log("stress: watchdog: stage '" + stuck + "' made no progress for 3 s; " + counters_dump(r));
        // A stage that never returns cannot be joined: leave without waiting.
        std::fflush(stdout);
        std::_Exit(1);
      }
    }
    pipeline.stop();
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
                  "cycle %d (%.1f s, %s): source %llu frames, rendered %llu, dropped %llu (camera %llu, capture->pose "
                  "%llu, pose->render %llu), unaccounted %llu; sim %llu steps, late %llu, skipped %llu; RSS after %ld KiB",
                  res.cycles, cycle_s, presets[res.cycles % 3], static_cast<unsigned long long>(given),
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
