#include "capture/charuco_calibration.hpp"

#include <opencv2/imgproc.hpp>

#include "runtime/errors.hpp"

namespace arfluid::capture {

CharucoCalibrator::CharucoCalibrator(const CharucoBoardSpec& spec, int min_corners)
    : board_(make_charuco_board(spec)), params_(cv::aruco::DetectorParameters::create()), min_corners_(min_corners) {
  params_->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
}

int CharucoCalibrator::add_view(const cv::Mat& image, const std::string& source) {
  if (size_.empty()) size_ = image.size();
  if (image.size() != size_)
    throw InputError(source, "view is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                 " but the first was " + std::to_string(size_.width) + "x" + std::to_string(size_.height));
  cv::Mat grey;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else grey = image;
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> marker_corners;
  cv::aruco::detectMarkers(grey, board_->dictionary, marker_corners, ids, params_);
  if (ids.empty()) return 0;
  cv::Mat corners, corner_ids;
  const int n = cv::aruco::interpolateCornersCharuco(marker_corners, ids, grey, board_, corners, corner_ids);
  if (n >= min_corners_) {
    corners_.push_back(corners);
    ids_.push_back(corner_ids);
  }
  return std::max(n, 0);
}

CameraCalibration CharucoCalibrator::calibrate(const std::string& source) const {
  if (views() < 4)
    throw InputError(source, "only " + std::to_string(views()) + " usable ChArUco views (need at least 4 with " +
                                 std::to_string(min_corners_) + "+ corners)");
  cv::Mat K, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  double rms = 0;
  try {
    rms = cv::aruco::calibrateCameraCharuco(corners_, ids_, board_, size_, K, dist, rvecs, tvecs);
  } catch (const cv::Exception& e) {
    throw InputError(source, "calibration failed (" + std::string(e.err) + "); use more varied views");
  }
  CameraCalibration c;
  c.image_width = size_.width;
  c.image_height = size_.height;
  c.camera_matrix = cv::Matx33d(K);
  c.distortion.assign(dist.begin<double>(), dist.end<double>());
  c.avg_reprojection_error = rms;
  return c;
}

}  // namespace arfluid::capture
