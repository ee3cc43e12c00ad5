// The synthetic camera: draws the world board and the tool marker (OpenCV's
// own marker images) at a scripted trajectory through a calibrated camera, and
// knows the true T_world_camera and T_world_tool of every frame. It is the
// default source, so arfluid runs with no camera attached, and the fixture of
// the tracking tests.
//
// Image formation: each marker is its own textured plane at its exact metric
// place (so no rounding of a composed sheet moves a corner), on white paper on a
// grey table; the tool is a marker on a white card. Rendered with `supersample`
// x `supersample` samples per pixel (area-averaged down), then the lens
// distortion of the calibration (when it has any), optional Gaussian blur and
// Gaussian noise (seeded per frame: the same script gives the same frames).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "capture/calibration.hpp"
#include "capture/frame_source.hpp"
#include "capture/markers.hpp"
#include "capture/plane_renderer.hpp"

namespace arfluid::capture {

// Where things are at time t (seconds). The camera hovers over the board,
// looking at `camera_target`, on a slow circle; the tool follows a Lissajous
// curve about `tool_centre`, spins about its own z and tilts about x and y.
struct SyntheticScript {
  Eigen::Vector3d camera_target{0.0, 0.0, 0.0};
  Eigen::Vector3d camera_centre{0.0, -0.12, 0.46};  // ~0.5 m from the board, looking down at ~15 degrees
  double camera_orbit_radius = 0.02;
  double camera_orbit_hz = 0.05;

  Eigen::Vector3d tool_centre{0.0, 0.0, 0.08};
  Eigen::Vector3d tool_amplitude{0.05, 0.035, 0.015};  // m
  Eigen::Vector3d tool_hz{0.2, 0.15, 0.25};
  double tool_spin_hz = 0.1;                       // turns per second about the tool's z
  double tool_tilt_x_rad = 0.3, tool_tilt_x_hz = 0.2;
  double tool_tilt_y_rad = 0.2, tool_tilt_y_hz = 0.13;
  std::vector<std::pair<double, double>> tool_hidden_s;  // [from, to) windows when the tool is out of sight

  Pose T_world_camera(double t_s) const;
  Pose T_world_tool(double t_s) const;
  bool tool_visible(double t_s) const;

  // Presets: "default" (moderate motion), "still" (nothing moves), "fast" (the
  // tool at up to ~1 m/s and ~360 deg/s), "hidden" (default, tool hidden 2-3 s).
  static SyntheticScript preset(const std::string& name, const std::string& source);
};

struct SyntheticOptions {
  double fps = 30;
  std::int64_t frames = 300;  // 10 s at 30 fps; < 0 runs forever
  int supersample = 2;
  double noise_sigma = 1.0;   // grey levels
  double blur_sigma = 0.0;    // pixels; 0 = none
  std::uint64_t seed = 1;
};

class SyntheticCamera final : public FrameSource {
 public:
  SyntheticCamera(CameraCalibration calib, MarkerLayout layout, SyntheticScript script, SyntheticOptions options);

  std::optional<StampedFrame> grab() override;
  std::string name() const override { return "synthetic camera"; }
  cv::Size frame_size() const override { return {calib_.image_width, calib_.image_height}; }
  double fps() const override { return options_.fps; }

  // Draws the scene at time t with the given poses, without advancing the
  // stream (the calibration test draws a ChArUco board with it, too).
  cv::Mat render(const Pose& T_world_camera, const Pose* T_world_tool, std::uint64_t noise_seed) const;
  // Draws any texture given in world frame on the table background.
  cv::Mat render_textures(const Pose& T_world_camera, const std::vector<std::pair<const PlaneTexture*, Pose>>& items,
                          std::uint64_t noise_seed) const;

  const SyntheticScript& script() const { return script_; }
  const CameraCalibration& calibration() const { return calib_; }

 private:
  CameraCalibration calib_;
  MarkerLayout layout_;
  SyntheticScript script_;
  SyntheticOptions options_;
  Eigen::Matrix3d K_hi_;           // camera matrix of the supersampled image
  cv::Mat distort_map_x_, distort_map_y_;  // ideal -> distorted image, empty without distortion
  PlaneTexture paper_;
  std::vector<PlaneTexture> board_markers_;
  PlaneTexture card_, tool_marker_;
  FrameId next_id_ = 0;
};

// The synthetic camera's exact calibration (calib/synthetic_1280x720.yaml):
// fx = fy = 900 px, principal point at the image centre, no distortion.
CameraCalibration synthetic_calibration(int width = 1280, int height = 720);

}  // namespace arfluid::capture
