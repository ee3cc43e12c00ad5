// The pose stage's per-frame work: detect, measure the world board and the
// tool, resolve the tool's planar flip, and filter both bodies.
//
// Bodies: the camera (T_world_camera, measured from the world board) and the
// tool (T_world_tool = T_world_camera * T_camera_tool). Each has a PoseFilter.
// When the board is hidden in a frame the camera filter's prediction places
// the tool. Flip: IPPE_SQUARE's two solutions; when the second's reprojection
// error is at least `ambiguity_ratio` times the first's, the first is clear;
// otherwise the solution nearer the tool filter's prediction (Mahalanobis) is
// taken. The filter's gate then rejects whatever flip is left.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "tracking/marker_detector.hpp"
#include "tracking/pose_filter.hpp"

namespace arfluid::tracking {

struct TrackerParams {
  PoseFilterParams camera_filter{};
  PoseFilterParams tool_filter{};
  double ambiguity_ratio = 3.0;
  double min_sigma_px = 0.1;  // floor of the corners' pixel noise
  int min_board_markers = 2;
};

struct TrackedFrame {
  std::int64_t frame_id = -1;
  std::int64_t t_ns = 0;  // the instant the frame shows (media time)

  bool world_found = false;
  Pose T_world_camera = Pose::Identity();  // measured from this frame (valid when world_found)
  int board_markers = 0;
  double board_rms_px = 0;

  bool tool_found = false;                   // the tool marker was detected and placed in the world
  Pose T_world_tool_raw = Pose::Identity();  // measured from this frame (valid when tool_found)
  double tool_rms_px = 0;
  bool tool_ambiguous = false;               // the flip was resolved by the prediction
  UpdateResult tool_update = UpdateResult::Rejected;

  PosePrediction camera;  // filtered T_world_camera at t_ns
  PosePrediction tool;    // filtered T_world_tool at t_ns
};

class Tracker {
 public:
  Tracker(capture::CameraCalibration calib, capture::MarkerLayout layout, TrackerParams params = {},
          cv::Ptr<cv::aruco::DetectorParameters> detector_params = tuned_detector_parameters());

  TrackedFrame process(std::int64_t frame_id, std::int64_t t_ns, const cv::Mat& image);

  const PoseFilter& camera_filter() const { return camera_filter_; }
  const PoseFilter& tool_filter() const { return tool_filter_; }
  const MarkerDetector& detector() const { return detector_; }

 private:
  MarkerDetector detector_;
  TrackerParams params_;
  PoseFilter camera_filter_, tool_filter_;
};

}  // namespace arfluid::tracking
