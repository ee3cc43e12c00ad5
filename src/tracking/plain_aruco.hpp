// The baseline every tracking benchmark prints beside ours: plain OpenCV 4.6
// aruco as its documentation shows it, with sub-pixel corners — detectMarkers
// with default DetectorParameters (plus CORNER_REFINE_SUBPIX),
// estimatePoseBoard for the world board, estimatePoseSingleMarkers for the
// tool, the last board pose kept while the board is not seen, no filter.
#pragma once

#include <optional>

#include <opencv2/aruco.hpp>

#include "capture/calibration.hpp"
#include "capture/markers.hpp"
#include "runtime/pose.hpp"

namespace arfluid::tracking {

class PlainAruco {
 public:
  PlainAruco(capture::CameraCalibration calib, capture::MarkerLayout layout);

  struct Result {
    std::optional<Pose> T_world_camera;  // measured in this frame
    std::optional<Pose> T_world_tool;    // through this frame's camera pose, or the last one
  };
  Result process(const cv::Mat& bgr);

 private:
  capture::CameraCalibration calib_;
  capture::MarkerLayout layout_;
  cv::Ptr<cv::aruco::DetectorParameters> params_;
  cv::Ptr<cv::aruco::Board> board_;
  std::optional<Pose> last_camera_;
};

}  // namespace arfluid::tracking
