#include "capture/synthetic_charuco.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace arfluid::capture {

namespace {

constexpr double kTexelM = 0.25e-3;  // printed resolution of the texture's level 0

}  // namespace

PlaneTexture charuco_texture(const CharucoBoardSpec& spec) {
  const int k = std::clamp(static_cast<int>(std::lround(spec.square_length / kTexelM)), 16, 400);
  const double texel = spec.square_length / k;
  const double w = spec.width(), h = spec.height();
  return make_plane_texture(printed_marker(draw_charuco_board(spec, k), k), texel,
                            {-0.5 * w - k * texel, 0.5 * h + k * texel, 0}, Eigen::Vector3d::UnitX(),
                            -Eigen::Vector3d::UnitY(), kPaperGrey);
}

Pose charuco_view(const CharucoBoardSpec& spec, const CameraCalibration& calib, int i) {
  // Distance at which the board spans `fill` of the image's width or height, whichever is tighter.
  const double span = std::max(spec.width() * calib.fx() / calib.image_width, spec.height() * calib.fy() / calib.image_height);
  const double tilt_x[3] = {-0.5, 0.0, 0.5}, tilt_y[3] = {-0.45, 0.0, 0.45}, fill[2] = {0.55, 0.4};
  const double ax = tilt_x[i % 3], ay = tilt_y[(i / 3) % 3] + 0.05 * (i % 5 - 2);
  const double dist = span / fill[(i / 9) % 2];
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.3 * std::sin(i), Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  Pose T_board_camera = Pose::Identity();
  // A camera looking down the board's -z, image down along the board's -y.
  T_board_camera.linear() = R * Eigen::Vector3d(1, -1, -1).asDiagonal();
  const double offset = 0.05 * dist;
  T_board_camera.translation() = R * Eigen::Vector3d(offset * std::cos(i), offset * std::sin(i), dist);
  return T_board_camera;
}

SyntheticCharucoViews::SyntheticCharucoViews(CameraCalibration calib, CharucoBoardSpec spec, std::int64_t views,
                                             SyntheticOptions options)
    : spec_(std::move(spec)),
      camera_(std::move(calib), default_marker_layout(), SyntheticScript{}, options),
      board_(charuco_texture(spec_)),
      views_(views) {}

std::optional<StampedFrame> SyntheticCharucoViews::grab() {
  if (next_id_ >= views_) {
    end_reason_ = "synthetic ChArUco views: all " + std::to_string(views_) + " views shown";
    return std::nullopt;
  }
  const Pose T_board_camera = charuco_view(spec_, camera_.calibration(), static_cast<int>(next_id_));
  cv::Mat bgr = camera_.render_textures(T_board_camera, {{&board_, Pose::Identity()}}, static_cast<std::uint64_t>(next_id_));
  return stamp_recorded_frame(next_id_++, std::move(bgr), fps());
}

}  // namespace arfluid::capture
