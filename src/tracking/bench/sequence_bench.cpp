#include "tracking/bench/sequence_bench.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "capture/calibration.hpp"
#include "capture/synthetic_camera.hpp"
#include "runtime/atomic_file.hpp"
#include "tracking/plain_aruco.hpp"
#include "tracking/tracker.hpp"

namespace arfluid::tracking {

namespace {

double elapsed_ms(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
}

std::string preset_of(const std::string& input) { return input.size() > 10 ? input.substr(10) : "default"; }

void print_scores(const Sequence& s, int from, int to) {
  std::printf("  %-18s %7s %7s %7s %7s %8s %6s %10s %11s %8s\n", "method", "found", "t p50", "t p95", "t max",
              "rot p50", "flips", "cam t p50", "cam rot p50", "ms p50");
  for (const MethodTrack* m : {&s.raw, &s.filtered, &s.plain}) {
    const TrackScore r = score(s.truth, *m, from, to);
    std::printf("  %-18s %7.3f %5.2fmm %5.2fmm %5.1fmm %6.2fdeg %6d %8.2fmm %9.3fdeg %8.2f\n", m->name.c_str(),
                r.found_share, r.t_p50_mm, r.t_p95_mm, r.t_max_mm, r.rot_p50_deg, r.flips, r.camera_t_p50_mm,
                r.camera_rot_p50_deg, r.ms_p50);
  }
}

}  // namespace

double sequence_length_s(const std::string& preset) {
  return preset == "stir" ? 6.5 : preset == "still" ? 3.0 : 5.0;
}

Sequence run_sequence(const SequenceOptions& o) {
  const std::string preset = preset_of(o.input);
  const capture::CameraCalibration calib =
      o.calib.empty() ? capture::synthetic_calibration() : capture::load_calibration(o.calib);
  capture::SyntheticOptions so;
  so.noise_sigma = o.noise;
  so.exposure_s = o.exposure_s;
  so.seed = o.seed;
  Sequence seq;
  seq.script = capture::SyntheticScript::preset(preset, o.input);
  so.frames = o.frames > 0 ? o.frames : std::llround(sequence_length_s(preset) * so.fps);
  seq.fps = so.fps;
  capture::SyntheticCamera camera(calib, capture::default_marker_layout(), seq.script, so);
  Tracker tracker(calib, capture::default_marker_layout());
  PlainAruco plain(calib, capture::default_marker_layout());
  if (!o.save_frames.empty()) std::filesystem::create_directories(o.save_frames);
  while (auto f = camera.grab()) {
    const cv::Mat& image = f->value.bgr;
    if (!o.save_frames.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "/%s_%06lld.png", preset.c_str(), static_cast<long long>(f->frame_id));
      std::vector<unsigned char> png;  // through the one atomic writer (runtime/atomic_file.hpp)
      cv::imencode(".png", image, png);
      write_file_atomically(o.save_frames + name, {reinterpret_cast<const char*>(png.data()), png.size()}, "the frame");
    }
    seq.truth.push_back(*f->value.truth);
    auto t0 = std::chrono::steady_clock::now();
    const TrackedFrame t = tracker.process(f->frame_id, f->value.media_ns, image);
    const double ours_ms = elapsed_ms(t0);
    seq.raw.tool.push_back(t.tool_found ? std::optional<Pose>(t.T_world_tool_raw) : std::nullopt);
    seq.raw.camera.push_back(t.world_found ? std::optional<Pose>(t.T_world_camera) : std::nullopt);
    seq.raw.ms.push_back(ours_ms);
    seq.filtered.tool.push_back(t.tool.has_pose() ? std::optional<Pose>(t.tool.pose) : std::nullopt);
    seq.filtered.camera.push_back(t.camera.has_pose() ? std::optional<Pose>(t.camera.pose) : std::nullopt);
    seq.filtered.ms.push_back(ours_ms);
    t0 = std::chrono::steady_clock::now();
    const PlainAruco::Result p = plain.process(image);
    seq.plain.ms.push_back(elapsed_ms(t0));
    seq.plain.tool.push_back(p.T_world_tool);
    seq.plain.camera.push_back(p.T_world_camera);
  }
  return seq;
}

void print_sequence_report(const SequenceOptions& o, const Sequence& s) {
  const int n = static_cast<int>(s.truth.size());
  std::printf("\n%s: %d frames at %.0f fps, exposure %.1f ms, noise %.1f grey levels (seed %llu), lens %s\n",
              o.input.c_str(), n, s.fps, o.exposure_s * 1e3, o.noise, o.seed,
              o.calib.empty() ? "exact (no distortion)" : o.calib.c_str());
  std::printf(" whole sequence:\n");
  print_scores(s, 0, n);
  if (s.script.stir_to_s > s.script.stir_from_s) {
    const int a = static_cast<int>(std::ceil(s.script.stir_from_s * s.fps)), b = static_cast<int>(s.script.stir_to_s * s.fps);
    std::printf(" stirring only (%.1f-%.1f s):\n", s.script.stir_from_s, s.script.stir_to_s);
    print_scores(s, a, b);
  }
  if (n >= static_cast<int>(s.fps)) {
    const int window = static_cast<int>(s.fps);
    std::printf(" filtered / raw mean error, worst 1 s window: %.3f (target <= 1; its floor, the raw error's running "
                "median over 25 frames with the motion known: %.3f)\n",
                worst_window_ratio(s.truth, s.filtered, s.raw, window),
                worst_window_ratio(s.truth, trailing_error_smoother(s.truth, s.raw, 25), s.raw, window));
  }
  else
    std::printf(" filtered / raw mean error, worst 1 s window: n/a (the sequence is shorter than 1 s)\n");
  for (int i = 1; i < n; ++i)
    if (s.truth[i].tool_visible && !s.truth[i - 1].tool_visible)
      std::printf(" back in view at frame %d: reacquired after %d frames (filtered), %d (raw), %d (plain OpenCV)\n", i,
                  frames_to_reacquire(s.truth, s.filtered, i), frames_to_reacquire(s.truth, s.raw, i),
                  frames_to_reacquire(s.truth, s.plain, i));
  if (preset_of(o.input) == "still") {
    const double raw = position_jitter_m(s.raw, n / 2, n), filt = position_jitter_m(s.filtered, n / 2, n);
    std::printf(" still tool jitter (second half): raw %.3f mm, filtered %.3f mm, ratio %.3f (target <= 0.25)\n",
                raw * 1e3, filt * 1e3, filt / raw);
  }
  std::fflush(stdout);
}

}  // namespace arfluid::tracking
