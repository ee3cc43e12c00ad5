// The synthetic camera: draws the world board and the tool marker (OpenCV's
// own marker images) at a scripted trajectory through a calibrated camera, and
// knows the true T_world_camera and T_world_tool of every frame. It is the
// default source, so arfluid runs with no camera attached, and the fixture of
// the tracking tests.
//
// Image formation: each marker is its own textured plane at its exact metric
// place (so no rounding of a composed sheet moves a corner), on white paper on a
// grey table; the tool is a marker on a white card, held by a hand when the
// script says so. Rendered with `supersample` x `supersample` samples per pixel
// (area-averaged down).
//
// Motion blur: frame n shows the instant t = n / fps at the middle of its
// exposure [t - e/2, t + e/2] (e = `exposure_s`), rendered as the mean of
// sub-exposures at evenly spaced instants, as many as keep the fastest image
// motion within `blur_step_px` per sub-exposure (at most `max_sub_exposures`).
// The board and the tool are integrated separately: the board over as many
// sub-exposures as the camera's own motion needs, the tool (and hand) over
// its region with as many as its motion in the image needs.
//
// Then the lens distortion of the calibration (when it has any), optional
// Gaussian blur, the script's light level, and Gaussian sensor noise (seeded
// per frame: the same script gives the same frames).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "capture/calibration.hpp"
#include "capture/frame_source.hpp"
#include "capture/hand_occluder.hpp"
#include "capture/markers.hpp"
#include "capture/plane_renderer.hpp"
#include "capture/synthetic_script.hpp"

namespace arfluid::capture {

struct SyntheticOptions {
  double fps = 30;
  std::int64_t frames = 300;  // 10 s at 30 fps; < 0 runs forever
  int supersample = 2;
  double noise_sigma = 1.0;   // grey levels
  double blur_sigma = 0.0;    // pixels; 0 = none
  double exposure_s = 1.0 / 60.0;  // 0: an instantaneous shutter, no motion blur
  double blur_step_px = 1.0;       // the most any point moves between two sub-exposures
  int max_sub_exposures = 32;
  std::uint64_t seed = 1;
};

class SyntheticCamera final : public FrameSource {
 public:
  SyntheticCamera(CameraCalibration calib, MarkerLayout layout, SyntheticScript script, SyntheticOptions options);

  std::optional<StampedFrame> grab() override;
  std::string name() const override { return "synthetic camera"; }
  cv::Size frame_size() const override { return {calib_.image_width, calib_.image_height}; }
  double fps() const override { return options_.fps; }

  // Frame at time t_s of the script, motion blur and all, without advancing the stream.
  cv::Mat render_at(double t_s, std::uint64_t noise_seed) const;
  // Draws the scene with the given poses through an instantaneous shutter,
  // without the hand or the script's light, without advancing the stream.
  cv::Mat render(const Pose& T_world_camera, const Pose* T_world_tool, std::uint64_t noise_seed) const;
  // Share of the tool marker's area seen at time t (in the frame, not under the hand).
  double tool_visible_fraction(double t_s) const;
  // Sub-exposures of the board and of the tool at time t (1: no motion blur).
  std::pair<int, int> sub_exposures(double t_s) const;
  // Draws any texture given in world frame on the table background.
  cv::Mat render_textures(const Pose& T_world_camera, const std::vector<std::pair<const PlaneTexture*, Pose>>& items,
                          std::uint64_t noise_seed) const;

  const SyntheticScript& script() const { return script_; }
  const SyntheticOptions& options() const { return options_; }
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

  void draw_board(cv::Mat& hi, const Eigen::Matrix3d& K, const Pose& T_camera_world) const;
  void draw_tool(cv::Mat& hi, const Eigen::Matrix3d& K, const Pose& T_camera_tool, double thumb_reach) const;
  cv::Mat finish(cv::Mat grey, double light_gain, std::uint64_t noise_seed) const;  // distortion, blur, light, noise
  cv::Mat downsample(const cv::Mat& hi, cv::Size size) const;
  // Draws the tool over `board` (CV_32F, output size) as the mean of n
  // sub-exposures spread over `span` seconds about t, within the tool's region.
  void composite_tool(cv::Mat& board, double t, double span, int n) const;
  std::vector<ConvexPiece> hand(double thumb_reach) const;             // hand_occluder.hpp, for this card
  std::vector<Eigen::Vector3d> tool_points(double thumb_reach) const;  // what bounds the tool and hand, tool frame
};

// The synthetic camera's exact calibration (calib/synthetic_1280x720.yaml):
// fx = fy = 900 px, principal point at the image centre, no distortion.
CameraCalibration synthetic_calibration(int width = 1280, int height = 720);

}  // namespace arfluid::capture
