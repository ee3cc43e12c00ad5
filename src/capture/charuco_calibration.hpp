// Camera calibration from views of a ChArUco board (OpenCV 4.6 API):
// cv::aruco::detectMarkers, interpolateCornersCharuco for the chessboard
// corners, calibrateCameraCharuco for the intrinsics (k1 k2 p1 p2 k3).
#pragma once

#include <string>
#include <vector>

#include <opencv2/aruco/charuco.hpp>

#include "capture/calibration.hpp"
#include "capture/charuco_board.hpp"

namespace arfluid::capture {

class CharucoCalibrator {
 public:
  explicit CharucoCalibrator(const CharucoBoardSpec& spec, int min_corners = 8);

  // Detects the board in one view; keeps it when at least min_corners corners
  // are found. Returns the number of corners found (0 when none). Throws
  // InputError naming `source` when the view's size differs from the first's.
  int add_view(const cv::Mat& image, const std::string& source);
  int views() const { return static_cast<int>(corners_.size()); }

  // Calibrates from the views kept; throws InputError naming `source` when
  // there are fewer than 4 views. Fills avg_reprojection_error (pixels, RMS).
  CameraCalibration calibrate(const std::string& source) const;

 private:
  cv::Ptr<cv::aruco::CharucoBoard> board_;
  cv::Ptr<cv::aruco::DetectorParameters> params_;
  int min_corners_;
  cv::Size size_;
  std::vector<cv::Mat> corners_, ids_;
};

}  // namespace arfluid::capture
