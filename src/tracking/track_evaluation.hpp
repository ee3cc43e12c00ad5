// Scores a tracked sequence against the synthetic camera's truth, the same way
// for every method (our raw measurements, our filtered output, plain OpenCV),
// so the tests and `arfluid bench track` judge by one rule.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "capture/frame_source.hpp"
#include "runtime/pose.hpp"

namespace arfluid::tracking {

// One method's output over a sequence: per frame, the tool and camera poses
// it reported (none where it reported nothing) and its processing time.
struct MethodTrack {
  std::string name;
  std::vector<std::optional<Pose>> tool;    // T_world_tool
  std::vector<std::optional<Pose>> camera;  // T_world_camera
  std::vector<double> ms;                   // per-frame processing time, ms (empty: not timed)
};

// Frames [from, to) of a sequence scored against truth.
struct TrackScore {
  int eligible = 0;          // frames with at least `min_visible` of the tool marker in view
  double found_share = 0;    // of those, the share with a tool pose
  int scored = 0;            // frames with a pose while the tool is visible at all
  double t_p50_mm = 0, t_p95_mm = 0, t_max_mm = 0;
  double rot_p50_deg = 0;
  int flips = 0;             // poses off by more than 20 degrees
  double camera_t_p50_mm = 0, camera_rot_p50_deg = 0;
  double ms_p50 = 0;
};

inline constexpr double kFlipDeg = 20.0;

TrackScore score(const std::vector<capture::FrameTruth>& truth, const MethodTrack& m, int from, int to,
                 double min_visible = 0.6);

// RMS distance (m) of the tool positions from their mean over frames [from, to).
double position_jitter_m(const MethodTrack& m, int from, int to);

// The worst ratio, over every window of `window` frames, of `a`'s mean
// translation error to `b`'s (frames where both have a pose and the tool is
// visible); 0 when no window has any.
double worst_window_ratio(const std::vector<capture::FrameTruth>& truth, const MethodTrack& a, const MethodTrack& b,
                          int window);

// The floor of worst_window_ratio against `raw`: a smoother that knows the
// motion (the truth) and smooths only the raw position error, each
// coordinate's median over the raw poses of the last `frames` frames (this one
// included). It lags nothing and removes white noise as a causal running
// median does, robust to a wild measurement as the filter's gate is; 25 frames
// takes a white jitter to a quarter (1.2533 / sqrt(25), the still-tool
// target). Its worst window is above 1 wherever the raw error is mostly bias,
// as on the bench's scripts: the smoothed noise, not lag, decides a window.
MethodTrack trailing_error_smoother(const std::vector<capture::FrameTruth>& truth, const MethodTrack& raw, int frames);

// Frames from `back` (the first frame the tool is visible again) until `m`
// reports a pose within `tolerance_m` of the truth; -1 if never.
int frames_to_reacquire(const std::vector<capture::FrameTruth>& truth, const MethodTrack& m, int back,
                        double tolerance_m = 0.01);

double quantile_of(std::vector<double> v, double q);  // of the finite values; NaN when none

}  // namespace arfluid::tracking
