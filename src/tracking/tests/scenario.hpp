// Test helper: runs the synthetic camera through the tracker and collects,
// per frame, the errors against the truth the camera knows.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "capture/synthetic_camera.hpp"
#include "tracking/tracker.hpp"

namespace arfluid::tracking::testing {

struct FrameErrors {
  capture::FrameTruth truth;
  TrackedFrame tracked;
  double world_t_m = NAN, world_rot_deg = NAN;      // raw T_world_camera
  double raw_t_m = NAN, raw_rot_deg = NAN;          // raw T_world_tool
  double filtered_t_m = NAN, filtered_rot_deg = NAN;  // filtered T_world_tool
};

inline double deg(double rad) { return rad * 180.0 / 3.14159265358979323846; }

inline std::vector<FrameErrors> run_scenario(capture::SyntheticCamera& camera, Tracker& tracker) {
  std::vector<FrameErrors> out;
  while (auto f = camera.grab()) {
    FrameErrors e;
    e.truth = *f->value.truth;
    e.tracked = tracker.process(f->frame_id, f->value.media_ns, f->value.bgr);
    const TrackedFrame& t = e.tracked;
    if (t.world_found) {
      e.world_t_m = (t.T_world_camera.translation() - e.truth.T_world_camera.translation()).norm();
      e.world_rot_deg = deg(rotation_angle_between(t.T_world_camera, e.truth.T_world_camera));
    }
    if (t.tool_found) {
      e.raw_t_m = (t.T_world_tool_raw.translation() - e.truth.T_world_tool.translation()).norm();
      e.raw_rot_deg = deg(rotation_angle_between(t.T_world_tool_raw, e.truth.T_world_tool));
    }
    if (t.tool.has_pose()) {
      e.filtered_t_m = (t.tool.pose.translation() - e.truth.T_world_tool.translation()).norm();
      e.filtered_rot_deg = deg(rotation_angle_between(t.tool.pose, e.truth.T_world_tool));
    }
    out.push_back(e);
  }
  return out;
}

// Quantile (0..1) of the finite values.
inline double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

template <typename F>
std::vector<double> collect(const std::vector<FrameErrors>& frames, F f) {
  std::vector<double> v;
  for (const auto& e : frames) v.push_back(f(e));
  return v;
}

}  // namespace arfluid::tracking::testing
