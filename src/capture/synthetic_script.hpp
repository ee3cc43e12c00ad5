// Where everything the synthetic camera films is at time t (seconds): the
// camera, the tool, the hand that holds it, and the light. Presets name the
// trajectories the tests and benchmarks use.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "runtime/pose.hpp"

namespace arfluid::capture {

// The camera hovers over the board, looking at `camera_target` (swaying by
// camera_pan_m along x: a hand-held camera panning), on a slow circle. The
// tool follows a Lissajous curve about `tool_centre`, spins about its own z
// and tilts about x and y; during the stir window it also circles at
// stir_radius_m, stir_hz turns a second, twisting about its z (ramped in and
// out over stir_ramp_s, so speeds stay continuous).
struct SyntheticScript {
  Eigen::Vector3d camera_target{0.0, 0.0, 0.0};
  Eigen::Vector3d camera_centre{0.0, -0.12, 0.46};  // ~0.5 m from the board, looking down at ~15 degrees
  double camera_orbit_radius = 0.02;
  double camera_orbit_hz = 0.05;
  double camera_pan_m = 0.0, camera_pan_hz = 0.0;

  Eigen::Vector3d tool_centre{0.0, 0.0, 0.08};
  Eigen::Vector3d tool_amplitude{0.05, 0.035, 0.015};  // m
  Eigen::Vector3d tool_hz{0.2, 0.15, 0.25};
  Eigen::Matrix3d tool_base_rotation = Eigen::Matrix3d::Identity();  // applied before spin and tilts
  double tool_spin_hz = 0.1;                       // turns per second about the tool's z
  double tool_tilt_x_rad = 0.3, tool_tilt_x_hz = 0.2;
  double tool_tilt_y_rad = 0.2, tool_tilt_y_hz = 0.13;
  std::vector<std::pair<double, double>> tool_hidden_s;  // [from, to) windows when the tool is out of sight

  double stir_from_s = 0.0, stir_to_s = 0.0, stir_ramp_s = 0.25;
  double stir_radius_m = 0.0, stir_hz = 0.0;
  double stir_twist_rad = 0.0, stir_twist_hz = 0.0;

  // A hand holds the tool (hand_occluder.hpp): palm and arm beside the card,
  // the thumb over the marker's edge, reaching in and out at thumb_hz.
  bool hand = false;
  double thumb_hz = 0.4;
  // The light: brightness dips by light_dim_depth (0..1) at light_dim_hz.
  double light_dim_depth = 0.0, light_dim_hz = 0.0;

  Pose T_world_camera(double t_s) const;
  Pose T_world_tool(double t_s) const;
  bool tool_visible(double t_s) const;
  double thumb_reach(double t_s) const;  // 0 (thumb off the marker) .. 1 (furthest in)
  double light_gain(double t_s) const;   // 1 - light_dim_depth .. 1

  // Presets: "default" (moderate motion), "still" (nothing moves), "fast" (the
  // tool at up to ~1 m/s and ~360 deg/s), "hidden" (default, tool hidden 2-3 s),
  // "stir" (hand-held tool stirred at >= 1 m/s and >= 400 deg/s, camera panning,
  // light dimming, tool hidden 1 s), "far" (a small, nearly fronto-parallel tool).
  static SyntheticScript preset(const std::string& name, const std::string& source);
};

}  // namespace arfluid::capture
