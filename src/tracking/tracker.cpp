#include "tracking/tracker.hpp"

#include "tracking/blur_correction.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "runtime/time.hpp"

namespace arfluid::tracking {

namespace {

std::vector<cv::Point2f> project(const capture::CameraCalibration& calib, const Pose& T_camera_body,
                                 const std::vector<cv::Point3f>& points) {
  cv::Matx33d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = T_camera_body.linear()(r, c);
  cv::Vec3d rvec, tvec(T_camera_body.translation().x(), T_camera_body.translation().y(), T_camera_body.translation().z());
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point2f> px;
  cv::projectPoints(points, rvec, tvec, calib.camera_matrix, calib.distortion, px);
  return px;
}

// The pose `dt` seconds on at the prediction's velocities.
Pose advance(const PosePrediction& p, double dt) {
  Pose T = p.pose;
  T.translation() += p.velocity * dt;
  const double a = p.angular_velocity.norm() * dt;
  if (a > 1e-12) T.linear() = Eigen::AngleAxisd(a, p.angular_velocity.normalized()).toRotationMatrix() * T.linear();
  return T;
}

}  // namespace

std::vector<cv::Point2f> Tracker::predicted_corner_motion(const Pose& T_camera_world, const PosePrediction& tool) const {
  if (params_.exposure_s <= 0 || !tool.has_pose()) return {};
  const auto c = detector_.layout().tool_corners();
  const std::vector<cv::Point3f> corners(c.begin(), c.end());
  const double h = 0.5 * params_.exposure_s;
  const auto a = project(detector_.calibration(), T_camera_world * advance(tool, -h), corners);
  const auto b = project(detector_.calibration(), T_camera_world * advance(tool, h), corners);
  std::vector<cv::Point2f> motion(a.size());
  for (size_t i = 0; i < a.size(); ++i) motion[i] = b[i] - a[i];
  return motion;
}

cv::Rect Tracker::predicted_region(const Pose& T_camera_world, const PosePrediction& tool, double blur_px) const {
  // The card around the marker (~1.5 marker lengths), where the prediction puts it.
  std::vector<cv::Point3f> card;
  for (const cv::Point3f& p : detector_.layout().tool_corners()) card.push_back(1.5f * p);
  const auto px = project(detector_.calibration(), T_camera_world * tool.pose, card);
  for (const cv::Point2f& p : px)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::abs(p.x) > 1e6 || std::abs(p.y) > 1e6) return {};
  const int grow = static_cast<int>(std::ceil(0.5 * blur_px + params_.region_margin_px));
  cv::Rect r = cv::boundingRect(px);
  return cv::Rect(r.x - grow, r.y - grow, r.width + 2 * grow, r.height + 2 * grow);
}

Tracker::Tracker(capture::CameraCalibration calib, capture::MarkerLayout layout, TrackerParams params,
                 cv::Ptr<cv::aruco::DetectorParameters> detector_params)
    : detector_(std::move(calib), std::move(layout), std::move(detector_params), params.min_sigma_px,
                params.min_board_markers),
      params_(params), camera_filter_(params.camera_filter), tool_filter_(params.tool_filter) {}

TrackedFrame Tracker::process(std::int64_t frame_id, std::int64_t t_ns, const cv::Mat& image) {
  TrackedFrame out;
  out.frame_id = frame_id;
  out.t_ns = t_ns;
  const cv::Mat grey = to_grey(image);
  const Detections d = detector_.detect_grey(grey);
  detector_.adapt_scale(d, grey.size());

  if (const auto board = detector_.world_board(d)) {
    out.world_found = true;
    out.T_world_camera = board->T_camera_body.inverse();
    out.board_markers = board->markers;
    out.board_rms_px = board->rms_px;
    camera_filter_.update(t_ns, out.T_world_camera, inverse_pose_covariance(board->T_camera_body, board->covariance));
  }
  out.camera = camera_filter_.predict(t_ns);

  const bool placed = out.world_found || out.camera.has_pose();
  const Pose T_world_camera = out.world_found ? out.T_world_camera : out.camera.pose;
  const PosePrediction predicted = tool_filter_.predict(t_ns);
  std::optional<ToolCandidates> tool;
  if (placed) {
    const Pose T_camera_world = T_world_camera.inverse();
    const std::vector<cv::Point2f> motion = predicted_corner_motion(T_camera_world, predicted);
    for (const cv::Point2f& m : motion) out.tool_blur_px = std::max(out.tool_blur_px, static_cast<double>(cv::norm(m)));
    std::optional<std::vector<cv::Point2f>> corners;
    for (size_t i = 0; i < d.ids.size() && !corners; ++i)
      if (d.ids[i] == detector_.layout().tool.id) corners = d.corners[i];
    if (!corners && params_.region_search) {
      cv::Rect region;
      if (predicted.has_pose()) {
        region = predicted_region(T_camera_world, predicted, out.tool_blur_px);
      } else if (last_seen_ns_ >= 0 && t_ns - last_seen_ns_ <= s_to_ns(params_.reacquire_window_s)) {
        PosePrediction last;
        last.state = TrackState::Coasting;
        last.pose = last_seen_tool_;
        region = predicted_region(T_camera_world, last, 0.0);
        const int m = static_cast<int>(params_.reacquire_margin_px);
        region = cv::Rect(region.x - m, region.y - m, region.width + 2 * m, region.height + 2 * m);
      }
      if (!region.empty()) {
        corners = detector_.find_tool_in(grey, region);
        out.tool_from_region = corners.has_value();
      }
    }
    if (corners) {
      if (out.tool_blur_px > params_.min_blur_px) *corners = undo_blur_widening(*corners, motion, params_.blur_widening_rate);
      tool = detector_.tool_from_corners(*corners, params_.blur_sigma_per_px * out.tool_blur_px);
      out.tool_from_region = out.tool_from_region && tool.has_value();
    }
  }
  out.detect_done_ns = now_ns();
  if (tool) {
    int pick = 0;
    Pose candidate[2];
    Matrix6d cov[2];
    for (int i = 0; i < tool->count; ++i) {
      candidate[i] = T_world_camera * tool->solution[i].T_camera_body;
      cov[i] = to_world_covariance(T_world_camera, tool->solution[i].covariance);
    }
    if (tool->count == 2 && tool->error_ratio < params_.ambiguity_ratio && predicted.has_pose()) {
      out.tool_ambiguous = true;
      if (tool_filter_.mahalanobis2(t_ns, candidate[1], cov[1]) < tool_filter_.mahalanobis2(t_ns, candidate[0], cov[0]))
        pick = 1;
    }
    out.tool_found = true;
    out.T_world_tool_raw = candidate[pick];
    out.tool_rms_px = tool->solution[pick].rms_px;
    const double usual = std::max(usual_tool_rms_px_, params_.min_sigma_px);
    const bool odd = usual_tool_rms_px_ > 0 && predicted.has_pose() && out.tool_rms_px > params_.odd_rms_ratio * usual &&
                     odd_in_row_ < 2;
    const double log_rms = std::log(std::max(out.tool_rms_px, 1e-4));
    usual_tool_rms_px_ = usual_tool_rms_px_ > 0 ? std::exp(0.8 * std::log(usual_tool_rms_px_) + 0.2 * log_rms)
                                                : std::exp(log_rms);
    odd_in_row_ = odd ? odd_in_row_ + 1 : 0;
    out.tool_odd = odd;
    out.tool_update = odd ? UpdateResult::Rejected : tool_filter_.update(t_ns, candidate[pick], cov[pick]);
    if (out.tool_update != UpdateResult::Rejected) {
      last_seen_tool_ = candidate[pick];
      last_seen_ns_ = t_ns;
    }
  }
  out.tool = tool_filter_.predict(t_ns);
  out.filter_done_ns = now_ns();
  return out;
}

}  // namespace arfluid::tracking
