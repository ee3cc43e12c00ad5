#include "tracking/marker_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace arfluid::tracking {

Pose pose_from_rodrigues(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat Rm;
  cv::Rodrigues(rvec, Rm);
  Pose T = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = Rm.at<double>(r, c);
    T.translation()[r] = tvec.at<double>(r);
  }
  return T;
}

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

double sigma_from_rms(double rms_px, int points, double floor_px) {
  const int dof = 2 * points - 6;
  const double s = dof > 0 ? rms_px * std::sqrt(2.0 * points / dof) : rms_px;
  return std::max(s, floor_px);
}

}  // namespace

void set_subpixel_corners(cv::aruco::DetectorParameters& p) {
  p.cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  p.cornerRefinementWinSize = 4;
  p.cornerRefinementMaxIterations = 30;
  p.cornerRefinementMinAccuracy = 0.01;
}

cv::Ptr<cv::aruco::DetectorParameters> tuned_detector_parameters() {
  auto p = cv::aruco::DetectorParameters::create();
  p->useAruco3Detection = true;
  // Markers of interest are at least ~3% of the image's longer side (38 px at
  // 1280): candidates are searched on a copy scaled to make those 16 px. (At
  // 4% / 32 px OpenCV 4.6 misses a rotated tool marker near other markers.)
  p->minSideLengthCanonicalImg = 16;
  p->minMarkerLengthRatioOriginalImg = 0.03f;
  // Thresholding at three window sizes is enough for printed markers at these scales.
  p->adaptiveThreshWinSizeMin = 5;
  p->adaptiveThreshWinSizeMax = 25;
  p->adaptiveThreshWinSizeStep = 10;
  set_subpixel_corners(*p);
  return p;
}

cv::Ptr<cv::aruco::DetectorParameters> blur_detector_parameters() {
  auto p = cv::aruco::DetectorParameters::create();
  // A marker smeared by a third of its size still has a dark core: windows up
  // to 95 px threshold it whole, a small constant keeps its faded border.
  p->adaptiveThreshWinSizeMin = 15;
  p->adaptiveThreshWinSizeMax = 95;
  p->adaptiveThreshWinSizeStep = 20;
  p->adaptiveThreshConstant = 3;
  p->polygonalApproxAccuracyRate = 0.12;           // corners rounded by rotation blur
  p->perspectiveRemoveIgnoredMarginPerCell = 0.35;  // read the cells' centres only
  p->maxErroneousBitsInBorderRate = 0.7;
  p->errorCorrectionRate = 1.0;
  p->minOtsuStdDev = 2.0;
  set_subpixel_corners(*p);
  return p;
}

cv::Mat to_grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

MarkerDetector::MarkerDetector(capture::CameraCalibration calib, capture::MarkerLayout layout,
                               cv::Ptr<cv::aruco::DetectorParameters> params, double min_sigma_px,
                               int min_board_markers)
    : calib_(std::move(calib)), layout_(std::move(layout)),
      params_(cv::makePtr<cv::aruco::DetectorParameters>(*params)),  // our own copy: adapt_scale changes it
      blur_params_(blur_detector_parameters()), min_sigma_px_(min_sigma_px), min_board_markers_(min_board_markers) {}

Detections MarkerDetector::detect(const cv::Mat& image) const { return detect_grey(to_grey(image)); }

Detections MarkerDetector::detect_grey(const cv::Mat& grey) const {
  Detections d;
  cv::aruco::detectMarkers(grey, layout_.dictionary, d.corners, d.ids, params_);
  return d;
}

void MarkerDetector::adapt_scale(const Detections& d, cv::Size image) {
  constexpr double kMinRatio = 0.012, kMaxRatio = 0.03;
  double smallest = 1e9;
  for (const auto& c : d.corners)
    for (int k = 0; k < 4; ++k) smallest = std::min(smallest, static_cast<double>(cv::norm(c[k] - c[(k + 1) % 4])));
  // 0.6, not more: at 3/4 a board of 46 px markers (0.85 m away) was found
  // in only 2 frames of 3 (the next frame's scale lost its smallest markers,
  // the one after found none and fell back to 1.2%).
  const double ratio = d.corners.empty() ? kMinRatio : 0.6 * smallest / std::max(image.width, image.height);
  params_->minMarkerLengthRatioOriginalImg = static_cast<float>(std::clamp(ratio, kMinRatio, kMaxRatio));
}

std::optional<std::vector<cv::Point2f>> MarkerDetector::find_tool_in(const cv::Mat& grey, cv::Rect region) const {
  region &= cv::Rect(0, 0, grey.cols, grey.rows);
  if (region.width < 16 || region.height < 16) return std::nullopt;
  Detections d;
  cv::aruco::detectMarkers(grey(region), layout_.dictionary, d.corners, d.ids, blur_params_);
  for (size_t i = 0; i < d.ids.size(); ++i) {
    if (d.ids[i] != layout_.tool.id) continue;
    for (cv::Point2f& c : d.corners[i]) c += cv::Point2f(static_cast<float>(region.x), static_cast<float>(region.y));
    return d.corners[i];
  }
  return std::nullopt;
}

namespace {

// Each marker's RMS corner residual (px) under the pose (rvec, tvec); the
// markers' corners are consecutive fours of obj / img.
std::vector<double> marker_residuals(const std::vector<cv::Point3f>& obj, const std::vector<cv::Point2f>& img,
                                     const capture::CameraCalibration& calib, const cv::Mat& rvec, const cv::Mat& tvec) {
  std::vector<cv::Point2f> proj;
  cv::projectPoints(obj, rvec, tvec, calib.camera_matrix, calib.distortion, proj);
  std::vector<double> rms(img.size() / 4, 0.0);
  for (size_t i = 0; i < img.size(); ++i) {
    const cv::Point2f r = proj[i] - img[i];
    rms[i / 4] += r.dot(r) / 8.0;  // 4 corners x 2 coordinates
  }
  for (double& v : rms) v = std::sqrt(v);
  return rms;
}

}  // namespace

std::optional<PoseMeasurement> MarkerDetector::world_board(const Detections& d) const {
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  for (size_t i = 0; i < d.ids.size(); ++i) {
    const int index = layout_.board_index(d.ids[i]);
    if (index < 0) continue;
    const auto corners = layout_.world_corners(index);
    for (int k = 0; k < 4; ++k) {
      obj.push_back(corners[k]);
      img.push_back(d.corners[i][k]);
    }
  }
  if (static_cast<int>(obj.size() / 4) < min_board_markers_) return std::nullopt;
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(obj, img, calib_.camera_matrix, calib_.distortion, rvec, tvec, false, cv::SOLVEPNP_IPPE))
    return std::nullopt;
  cv::solvePnPRefineLM(obj, img, calib_.camera_matrix, calib_.distortion, rvec, tvec);
  // A marker the hand or the tool's card half covers is still decoded, but its
  // corners are wrong by a pixel or more, and one such marker tilts the board's
  // pose by a degree (several pixels at the tank's top). Drop the worst marker
  // while it stands out - its residual above kOutlierPx and above kOutlierRatio
  // times the median marker's - and solve again from the last pose, keeping
  // at least min_board_markers.
  constexpr double kOutlierPx = 0.5, kOutlierRatio = 3.0;
  std::vector<double> rms = marker_residuals(obj, img, calib_, rvec, tvec);
  while (static_cast<int>(rms.size()) > std::max(min_board_markers_, 3)) {
    std::vector<double> sorted = rms;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = sorted[sorted.size() / 2];
    const size_t worst = static_cast<size_t>(std::max_element(rms.begin(), rms.end()) - rms.begin());
    if (rms[worst] <= kOutlierPx || rms[worst] <= kOutlierRatio * median) break;
    obj.erase(obj.begin() + 4 * worst, obj.begin() + 4 * worst + 4);
    img.erase(img.begin() + 4 * worst, img.begin() + 4 * worst + 4);
    cv::solvePnPRefineLM(obj, img, calib_.camera_matrix, calib_.distortion, rvec, tvec);
    rms = marker_residuals(obj, img, calib_, rvec, tvec);
  }
  double mean_square = 0;  // every marker has 4 corners: the board's rms is that of the markers'
  for (const double r : rms) mean_square += r * r / static_cast<double>(rms.size());
  PoseMeasurement m;
  m.T_camera_body = pose_from_rodrigues(rvec, tvec);
  m.markers = static_cast<int>(obj.size() / 4);
  m.rms_px = std::sqrt(mean_square);
  m.covariance = pose_covariance(calib_.camera_matrix, m.T_camera_body, obj,
                                 sigma_from_rms(m.rms_px, static_cast<int>(img.size()), min_sigma_px_));
  return m;
}

std::optional<ToolCandidates> MarkerDetector::tool(const Detections& d) const {
  for (size_t i = 0; i < d.ids.size(); ++i)
    if (d.ids[i] == layout_.tool.id) return tool_from_corners(d.corners[i]);
  return std::nullopt;
}

std::optional<ToolCandidates> MarkerDetector::tool_from_corners(const std::vector<cv::Point2f>& corners,
                                                                double extra_sigma_px) const {
  const auto c = layout_.tool_corners();
  const std::vector<cv::Point3f> obj(c.begin(), c.end());
  std::vector<cv::Mat> rvecs, tvecs;
  const int n = cv::solvePnPGeneric(obj, corners, calib_.camera_matrix, calib_.distortion, rvecs, tvecs,
                                    false, cv::SOLVEPNP_IPPE_SQUARE);
  if (n < 1) return std::nullopt;
  ToolCandidates out;
  out.count = std::min(n, 2);
  for (int i = 0; i < out.count; ++i) {
    PoseMeasurement& m = out.solution[i];
    m.T_camera_body = pose_from_rodrigues(rvecs[i], tvecs[i]);
    std::vector<cv::Point2f> proj;
    cv::projectPoints(obj, rvecs[i], tvecs[i], calib_.camera_matrix, calib_.distortion, proj);
    double sum2 = 0;
    for (int k = 0; k < 4; ++k) {
      const cv::Point2f r = proj[k] - corners[k];
      sum2 += r.dot(r);
    }
    m.rms_px = std::sqrt(sum2 / 8.0);
    m.markers = 1;
    const double sigma = std::hypot(sigma_from_rms(m.rms_px, 4, min_sigma_px_), extra_sigma_px);
    m.covariance = pose_covariance(calib_.camera_matrix, m.T_camera_body, obj, sigma);
  }
  out.error_ratio = out.count == 2 ? out.solution[1].rms_px / std::max(out.solution[0].rms_px, 1e-9)
                                   : std::numeric_limits<double>::infinity();
  return out;
}

Matrix6d pose_covariance(const cv::Matx33d& K, const Pose& T, const std::vector<cv::Point3f>& points, double sigma_px) {
  Matrix6d JtJ = Matrix6d::Zero();
  for (const cv::Point3f& X : points) {
    const Eigen::Vector3d RX = T.linear() * Eigen::Vector3d(X.x, X.y, X.z);
    const Eigen::Vector3d P = RX + T.translation();
    const double iz = 1.0 / P.z();
    Eigen::Matrix<double, 2, 3> dproj;
    dproj << K(0, 0) * iz, 0, -K(0, 0) * P.x() * iz * iz, 0, K(1, 1) * iz, -K(1, 1) * P.y() * iz * iz;
    Eigen::Matrix<double, 3, 6> dP;
    dP.leftCols<3>() = Eigen::Matrix3d::Identity();  // dP/ddp
    dP.rightCols<3>() = -skew(RX);                   // dP/ddtheta: Exp(dtheta) R X ~ R X + dtheta x R X
    const Eigen::Matrix<double, 2, 6> J = dproj * dP;
    JtJ += J.transpose() * J;
  }
  return sigma_px * sigma_px * JtJ.ldlt().solve(Matrix6d::Identity());
}

Matrix6d inverse_pose_covariance(const Pose& T_camera_world, const Matrix6d& cov) {
  // T_wc = T_cw^-1: R_wc' = R_wc Exp(-dtheta) = Exp(-R_wc dtheta) R_wc and
  // p_wc' = -R_wc' (t + dp) ~ p_wc - R_wc dp - R_wc [t]x dtheta.
  const Eigen::Matrix3d Rwc = T_camera_world.linear().transpose();
  Matrix6d G = Matrix6d::Zero();
  G.block<3, 3>(0, 0) = -Rwc;
  G.block<3, 3>(0, 3) = -Rwc * skew(T_camera_world.translation());
  G.block<3, 3>(3, 3) = -Rwc;
  return G * cov * G.transpose();
}

Matrix6d to_world_covariance(const Pose& T_world_camera, const Matrix6d& cov) {
  Matrix6d G = Matrix6d::Zero();
  G.block<3, 3>(0, 0) = T_world_camera.linear();
  G.block<3, 3>(3, 3) = T_world_camera.linear();
  return G * cov * G.transpose();
}

}  // namespace arfluid::tracking
