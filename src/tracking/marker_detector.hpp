// ArUco detection and planar pose of the world board and the tool marker, with
// each pose's covariance from its corners' reprojection error.
//
// Detection is cv::aruco::detectMarkers (OpenCV 4.6 has no ArucoDetector) with
// parameters for speed and corner accuracy: the ArUco3 fast mode (Romero-Ramirez
// et al. 2018) finds candidates on an image scaled so that the smallest marker
// of interest (`minMarkerLengthRatioOriginalImg` of the image's longer side) is
// `minSideLengthCanonicalImg` pixels, and sub-pixel refinement puts the corners
// back on the full image.
//
// World board: one solvePnP (IPPE, then Levenberg-Marquardt) over every corner
// of every visible board marker, in the world frame of markers.hpp, giving
// T_camera_world. Tool: solvePnPGeneric(SOLVEPNP_IPPE_SQUARE) returns both
// solutions of the planar ambiguity, best first, with their reprojection
// errors; the tracker chooses between them.
//
// Covariance: with the corners' pixel noise sigma (estimated from the residual,
// sigma^2 = sum r^2 / (2N - 6), floored), the pose covariance over [dp, dtheta]
// in the camera frame (p' = p + dp, R' = Exp(dtheta) R) is sigma^2 (J^T J)^-1,
// J the 2N x 6 Jacobian of the pinhole projections.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include "capture/calibration.hpp"
#include "capture/markers.hpp"
#include "runtime/pose.hpp"
#include "tracking/pose_filter.hpp"

namespace arfluid::tracking {

// Our parameters: ArUco3 fast mode, sub-pixel corners.
cv::Ptr<cv::aruco::DetectorParameters> tuned_detector_parameters();
// For a region where the tool is expected but the full-frame pass missed it
// (mostly motion blur): full resolution, wide thresholding windows, rounder
// corners accepted, bits read nearer the cells' centres, more border errors
// and bit errors corrected. Too lax for a whole frame; the filter's gate
// checks what it finds.
cv::Ptr<cv::aruco::DetectorParameters> blur_detector_parameters();

cv::Mat to_grey(const cv::Mat& image);  // BGR or grey in, grey out (no copy when grey)
// Sub-pixel corner refinement as both our parameter sets use it (window 4, 30 iterations, 0.01 px).
void set_subpixel_corners(cv::aruco::DetectorParameters& p);
// T_camera_body from OpenCV's rotation (Rodrigues) and translation vectors.
Pose pose_from_rodrigues(const cv::Mat& rvec, const cv::Mat& tvec);

struct Detections {
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
};

struct PoseMeasurement {
  Pose T_camera_body = Pose::Identity();
  Matrix6d covariance = Matrix6d::Identity();  // over [dp, dtheta], camera frame
  double rms_px = 0;                           // reprojection error, RMS over the 2N coordinates
  int markers = 0;
};

struct ToolCandidates {
  std::array<PoseMeasurement, 2> solution;  // best reprojection error first
  int count = 0;                            // 1 or 2
  double error_ratio = 0;                   // second's reprojection error / first's (infinity with one)
};

class MarkerDetector {
 public:
  MarkerDetector(capture::CameraCalibration calib, capture::MarkerLayout layout,
                 cv::Ptr<cv::aruco::DetectorParameters> params = tuned_detector_parameters(),
                 double min_sigma_px = 0.1, int min_board_markers = 2);

  Detections detect(const cv::Mat& image) const;  // BGR or grey
  Detections detect_grey(const cv::Mat& grey) const;
  // ArUco3's scale follows the markers: the next frame's smallest marker of
  // interest is set to 0.6 of the smallest side found in this one (between
  // 1.2% and 3% of the image's longer side; the smallest when none was found).
  void adapt_scale(const Detections& d, cv::Size image);
  double marker_length_ratio() const { return params_->minMarkerLengthRatioOriginalImg; }
  // The tool marker's corners found in `region` of the grey image with
  // blur_detector_parameters(), in full-image pixels; none when not found.
  std::optional<std::vector<cv::Point2f>> find_tool_in(const cv::Mat& grey, cv::Rect region) const;
  std::optional<PoseMeasurement> world_board(const Detections& d) const;  // T_camera_world
  std::optional<ToolCandidates> tool(const Detections& d) const;         // T_camera_tool
  // Both planar solutions from the tool's four corners; `extra_sigma_px`
  // (e.g. for motion blur) is added in quadrature to the corners' noise.
  std::optional<ToolCandidates> tool_from_corners(const std::vector<cv::Point2f>& corners,
                                                  double extra_sigma_px = 0) const;

  const capture::CameraCalibration& calibration() const { return calib_; }
  const capture::MarkerLayout& layout() const { return layout_; }

 private:
  capture::CameraCalibration calib_;
  capture::MarkerLayout layout_;
  cv::Ptr<cv::aruco::DetectorParameters> params_, blur_params_;
  double min_sigma_px_;
  int min_board_markers_;
};

// sigma^2 (J^T J)^-1 for body points seen at T_camera_body by pinhole K.
Matrix6d pose_covariance(const cv::Matx33d& K, const Pose& T_camera_body, const std::vector<cv::Point3f>& points,
                         double sigma_px);

// Covariance over [dp, dtheta] (world frame) of T_world_camera = T_camera_world^-1,
// from that of T_camera_world (camera frame).
Matrix6d inverse_pose_covariance(const Pose& T_camera_world, const Matrix6d& covariance_camera);

// Covariance over world-frame [dp, dtheta] of T_world_camera * T_camera_body,
// from that of T_camera_body (camera frame), the camera pose taken as exact.
Matrix6d to_world_covariance(const Pose& T_world_camera, const Matrix6d& covariance_camera);

}  // namespace arfluid::tracking
