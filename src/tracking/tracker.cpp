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

std::optional<Tracker::Quadratic> Tracker::recent_quadratic(std::int64_t t_ns) const {
  if (recent_.size() < 3 || t_ns - recent_.front().t_ns > s_to_ns(params_.fit_recent_span_s)) return std::nullopt;
  // Lagrange's quadratic through the three positions, its derivatives at t.
  const double t0 = ns_to_s(recent_[0].t_ns - t_ns), t1 = ns_to_s(recent_[1].t_ns - t_ns), t2 = ns_to_s(recent_[2].t_ns - t_ns);
  if (!(t0 < t1 && t1 < t2)) return std::nullopt;
  const Eigen::Vector3d &p0 = recent_[0].pose.translation(), &p1 = recent_[1].pose.translation(),
                        &p2 = recent_[2].pose.translation();
  const double w0 = 1.0 / ((t0 - t1) * (t0 - t2)), w1 = 1.0 / ((t1 - t0) * (t1 - t2)), w2 = 1.0 / ((t2 - t0) * (t2 - t1));
  Quadratic q;
  q.position = w0 * t1 * t2 * p0 + w1 * t0 * t2 * p1 + w2 * t0 * t1 * p2;
  q.velocity = -(w0 * (t1 + t2) * p0 + w1 * (t0 + t2) * p1 + w2 * (t0 + t1) * p2);
  q.acceleration = 2.0 * (w0 * p0 + w1 * p1 + w2 * p2);
  return q;
}

std::optional<PosePrediction> Tracker::extrapolate_recent(std::int64_t t_ns, const Eigen::Vector3d& camera_position) const {
  if (recent_.empty() || t_ns - recent_.back().t_ns > s_to_ns(params_.fit_recent_span_s)) return std::nullopt;
  const RecentMeasurement& last = recent_.back();
  const double dt = ns_to_s(t_ns - last.t_ns);
  if (!(dt >= 0)) return std::nullopt;
  PosePrediction out;
  out.state = TrackState::Tracking;
  auto turn_by = [](const Eigen::Vector3d& r) {
    return r.norm() > 1e-12 ? Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
  };
  if (last.has_velocity) {
    // The fitted velocities, constant acceleration between the last two fits.
    Eigen::Vector3d v = last.velocity, a = Eigen::Vector3d::Zero();
    if (recent_.size() >= 2 && recent_[recent_.size() - 2].has_velocity) {
      const RecentMeasurement& prev = recent_[recent_.size() - 2];
      const double span = ns_to_s(last.t_ns - prev.t_ns);
      if (span > 0) a = (last.velocity - prev.velocity) / span;
      if (a.norm() > params_.fit_max_accel) a *= params_.fit_max_accel / a.norm();  // a poor fit's velocity
    }
    // A smear shows the motion across the image, not along the line of
    // sight: there the velocity and acceleration come from the last three
    // positions (the derivatives of the quadratic through them).
    if (const auto q = recent_quadratic(last.t_ns)) {
      const Eigen::Vector3d u = (last.pose.translation() - camera_position).normalized();
      v += u * u.dot(q->velocity - v);
      a += u * u.dot(q->acceleration - a);
    }
    out.pose.translation() = last.pose.translation() + dt * v + 0.5 * dt * dt * a;
    out.velocity = v + dt * a;
    out.angular_velocity = last.angular_velocity;
    out.pose.linear() = turn_by(dt * last.angular_velocity) * last.pose.linear();
    return out;
  }
  const auto q = recent_quadratic(t_ns);
  if (!q) return std::nullopt;
  // Rotation: the last two at a constant rate.
  const double t1 = ns_to_s(recent_[1].t_ns - t_ns), t2 = ns_to_s(recent_[2].t_ns - t_ns);
  const Eigen::AngleAxisd turn(recent_[2].pose.linear() * recent_[1].pose.linear().transpose());
  out.velocity = q->velocity;
  out.angular_velocity = turn.axis() * turn.angle() / (t2 - t1);
  out.pose.translation() = q->position;
  out.pose.linear() = turn_by(out.angular_velocity * (-t2)) * recent_[2].pose.linear();
  return out;
}

Tracker::Tracker(capture::CameraCalibration calib, capture::MarkerLayout layout, TrackerParams params,
                 cv::Ptr<cv::aruco::DetectorParameters> detector_params)
    : detector_(std::move(calib), std::move(layout), std::move(detector_params), params.min_sigma_px,
                params.min_board_markers),
      params_(params), fitter_(detector_.calibration(), detector_.layout(), params.fit),
      camera_filter_(params.camera_filter), tool_filter_(params.tool_filter) {}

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
  const std::optional<PosePrediction> recent = extrapolate_recent(t_ns, T_world_camera.translation());
  // A smeared tool followed by the fit: when the full frame misses it, the
  // fit from the last fits' velocities goes first, and the region search
  // (~3 ms) runs only if that fails.
  std::optional<BlurFitResult> early_fit;
  bool tried_recent = false;
  if (placed) {
    const Pose T_camera_world = T_world_camera.inverse();
    const std::vector<cv::Point2f> motion = predicted_corner_motion(T_camera_world, predicted);
    for (const cv::Point2f& m : motion) out.tool_blur_px = std::max(out.tool_blur_px, static_cast<double>(cv::norm(m)));
    std::optional<std::vector<cv::Point2f>> corners;
    for (size_t i = 0; i < d.ids.size() && !corners; ++i)
      if (d.ids[i] == detector_.layout().tool.id) corners = d.corners[i];
    if (!corners && params_.blur_fit && recent && recent_.back().has_velocity &&
        out.tool_blur_px > params_.fit_min_blur_px) {
      const Eigen::Matrix3d& R_cw = T_camera_world.linear();
      out.fit_tried = tried_recent = true;
      BlurFitResult r = fitter_.fit(grey, T_camera_world * recent->pose, R_cw * recent->velocity,
                                    R_cw * recent->angular_velocity, params_.exposure_s);
      out.fit_ncc = r.ncc;
      if (r.verified) early_fit = r;
    }
    if (!corners && params_.region_search && !early_fit) {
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
  // The ArUco quad's pose: the flip chosen, the odd rule applied; folded in
  // below unless the blur fit measures the marker instead.
  struct QuadMeasurement {
    Pose T_camera_tool, T_world_tool;
    Matrix6d covariance;
    bool odd = false;
  };
  std::optional<QuadMeasurement> quad;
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
    out.tool_rms_px = tool->solution[pick].rms_px;
    const double usual = std::max(usual_tool_rms_px_, params_.min_sigma_px);
    const bool odd = usual_tool_rms_px_ > 0 && predicted.has_pose() && out.tool_rms_px > params_.odd_rms_ratio * usual &&
                     odd_in_row_ < 2;
    const double log_rms = std::log(std::max(out.tool_rms_px, 1e-4));
    usual_tool_rms_px_ = usual_tool_rms_px_ > 0 ? std::exp(0.8 * std::log(usual_tool_rms_px_) + 0.2 * log_rms)
                                                : std::exp(log_rms);
    odd_in_row_ = odd ? odd_in_row_ + 1 : 0;
    quad = QuadMeasurement{tool->solution[pick].T_camera_body, candidate[pick], cov[pick], odd};
  }

  // The blur fit: the marker measured from its pixels where it is smeared,
  // or where ArUco missed it or gave an odd quad.
  std::optional<BlurFitResult> fitted;
  const bool smeared = out.tool_blur_px > params_.fit_min_blur_px;
  const bool doubtful = !quad || quad->odd;
  if (early_fit) {
    fitted = early_fit;
  } else if (placed && params_.blur_fit && predicted.has_pose() && (smeared || doubtful)) {
    const Pose T_camera_world = T_world_camera.inverse();
    const Eigen::Matrix3d& R_cw = T_camera_world.linear();
    const PosePrediction& guess = recent ? *recent : predicted;
    Eigen::Vector3d v = R_cw * guess.velocity;
    const Eigen::Vector3d w = R_cw * guess.angular_velocity;
    const Pose from_prediction = T_camera_world * guess.pose;
    // The filter lags a motion that has just begun: when it predicts little
    // blur, the smear's direction comes from the image.
    if (!smeared) v = fitter_.seed_velocity(grey, quad ? quad->T_camera_tool : from_prediction, params_.exposure_s);
    out.fit_tried = true;
    BlurFitResult r;
    if (quad || !tried_recent || !recent) r = fitter_.fit(grey, quad ? quad->T_camera_tool : from_prediction, v, w, params_.exposure_s);
    if (!r.verified && quad) r = fitter_.fit(grey, from_prediction, v, w, params_.exposure_s);
    if (!r.verified && recent) {
      // The extrapolation strayed (a poor fit's velocity): from the filter's prediction.
      const Pose from_filter = T_camera_world * predicted.pose;
      const Eigen::Vector3d vf = smeared ? Eigen::Vector3d(R_cw * predicted.velocity)
                                         : fitter_.seed_velocity(grey, from_filter, params_.exposure_s);
      r = fitter_.fit(grey, from_filter, vf, R_cw * predicted.angular_velocity, params_.exposure_s);
    }
    out.fit_ncc = r.ncc;
    if (r.verified) fitted = r;
  }
  out.detect_done_ns = now_ns();
  std::optional<std::pair<Pose, Matrix6d>> measured;
  if (fitted) {
    out.tool_from_fit = true;
    measured.emplace(T_world_camera * fitted->T_camera_tool, to_world_covariance(T_world_camera, fitted->covariance));
  } else if (quad) {
    out.tool_odd = quad->odd;
    measured.emplace(quad->T_world_tool, quad->covariance);
  }
  if (measured) {
    out.tool_found = true;
    out.T_world_tool_raw = measured->first;
    out.tool_update = out.tool_odd ? UpdateResult::Rejected : tool_filter_.update(t_ns, measured->first, measured->second);
    if (out.tool_update != UpdateResult::Rejected) {
      last_seen_tool_ = measured->first;
      last_seen_ns_ = t_ns;
      if (out.tool_update != UpdateResult::Accepted) recent_.clear();  // a new track
      RecentMeasurement m;
      m.t_ns = t_ns;
      m.pose = measured->first;
      if (fitted) {
        // The smear gives the velocities up to a common sign: the one that
        // agrees with the motion since the last measurement (else the filter's).
        m.velocity = T_world_camera.linear() * fitted->velocity;
        m.angular_velocity = T_world_camera.linear() * fitted->angular_velocity;
        const Eigen::Vector3d moved = recent_.empty() ? predicted.velocity
                                                      : Eigen::Vector3d(m.pose.translation() - recent_.back().pose.translation());
        if (m.velocity.dot(moved) < 0) m.velocity = -m.velocity, m.angular_velocity = -m.angular_velocity;
        m.has_velocity = true;
      }
      recent_.push_back(m);
      if (recent_.size() > 3) recent_.erase(recent_.begin());
    }
  }
  out.tool = tool_filter_.predict(t_ns);
  out.filter_done_ns = now_ns();
  return out;
}

}  // namespace arfluid::tracking
