#include "tracking/plain_aruco.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "tracking/marker_detector.hpp"

namespace arfluid::tracking {

PlainAruco::PlainAruco(capture::CameraCalibration calib, capture::MarkerLayout layout)
    : calib_(std::move(calib)), layout_(std::move(layout)), params_(cv::aruco::DetectorParameters::create()) {
  params_->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<int> ids;
  for (int i = 0; i < layout_.world_board.marker_count(); ++i) {
    const auto c = layout_.world_corners(i);
    objects.emplace_back(c.begin(), c.end());
    ids.push_back(layout_.world_board.first_id + i);
  }
  board_ = cv::aruco::Board::create(objects, layout_.dictionary, ids);
}

PlainAruco::Result PlainAruco::process(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey, layout_.dictionary, corners, ids, params_);
  Result out;
  cv::Vec3d rvec, tvec;
  if (!ids.empty() && cv::aruco::estimatePoseBoard(corners, ids, board_, calib_.camera_matrix, calib_.distortion, rvec,
                                                   tvec) > 0) {
    out.T_world_camera = pose_from_rodrigues(cv::Mat(rvec), cv::Mat(tvec)).inverse();
    last_camera_ = out.T_world_camera;
  }
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] != layout_.tool.id || !last_camera_) continue;
    std::vector<cv::Vec3d> rvecs, tvecs;
    cv::aruco::estimatePoseSingleMarkers(std::vector<std::vector<cv::Point2f>>{corners[i]},
                                         static_cast<float>(layout_.tool.marker_length), calib_.camera_matrix,
                                         calib_.distortion, rvecs, tvecs);
    out.T_world_tool = *last_camera_ * pose_from_rodrigues(cv::Mat(rvecs[0]), cv::Mat(tvecs[0]));
  }
  return out;
}

}  // namespace arfluid::tracking
