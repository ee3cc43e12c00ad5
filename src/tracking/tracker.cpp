#include "tracking/tracker.hpp"

namespace arfluid::tracking {

Tracker::Tracker(capture::CameraCalibration calib, capture::MarkerLayout layout, TrackerParams params,
                 cv::Ptr<cv::aruco::DetectorParameters> detector_params)
    : detector_(std::move(calib), std::move(layout), std::move(detector_params), params.min_sigma_px,
                params.min_board_markers),
      params_(params), camera_filter_(params.camera_filter), tool_filter_(params.tool_filter) {}

TrackedFrame Tracker::process(std::int64_t frame_id, std::int64_t t_ns, const cv::Mat& image) {
  TrackedFrame out;
  out.frame_id = frame_id;
  out.t_ns = t_ns;
  const Detections d = detector_.detect(image);

  if (const auto board = detector_.world_board(d)) {
    out.world_found = true;
    out.T_world_camera = board->T_camera_body.inverse();
    out.board_markers = board->markers;
    out.board_rms_px = board->rms_px;
    camera_filter_.update(t_ns, out.T_world_camera, inverse_pose_covariance(board->T_camera_body, board->covariance));
  }
  out.camera = camera_filter_.predict(t_ns);

  const auto tool = detector_.tool(d);
  const bool placed = out.world_found || out.camera.has_pose();
  if (tool && placed) {
    const Pose T_world_camera = out.world_found ? out.T_world_camera : out.camera.pose;
    int pick = 0;
    Pose candidate[2];
    Matrix6d cov[2];
    for (int i = 0; i < tool->count; ++i) {
      candidate[i] = T_world_camera * tool->solution[i].T_camera_body;
      cov[i] = to_world_covariance(T_world_camera, tool->solution[i].covariance);
    }
    if (tool->count == 2 && tool->error_ratio < params_.ambiguity_ratio && tool_filter_.predict(t_ns).has_pose()) {
      out.tool_ambiguous = true;
      if (tool_filter_.mahalanobis2(t_ns, candidate[1], cov[1]) < tool_filter_.mahalanobis2(t_ns, candidate[0], cov[0]))
        pick = 1;
    }
    out.tool_found = true;
    out.T_world_tool_raw = candidate[pick];
    out.tool_rms_px = tool->solution[pick].rms_px;
    out.tool_update = tool_filter_.update(t_ns, candidate[pick], cov[pick]);
  }
  out.tool = tool_filter_.predict(t_ns);
  return out;
}

}  // namespace arfluid::tracking
