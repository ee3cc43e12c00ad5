// ChArUco calibration recovers the synthetic camera: the board (drawn by
// OpenCV) is rendered by the synthetic camera at varied poses and the focal
// length comes back within 1%.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "capture/charuco_calibration.hpp"
#include "capture/synthetic_camera.hpp"
#include "runtime/errors.hpp"

using namespace arfluid;
using namespace arfluid::capture;

TEST(CharucoCalibration, RecoversTheSyntheticFocalLength) {
  CharucoBoardSpec spec;
  spec.squares_x = 8, spec.squares_y = 6, spec.square_length = 0.03, spec.marker_length = 0.022;
  auto board = make_charuco_board(spec);
  const int k = 120;  // texels per square: 0.25 mm, about half an output pixel at 0.35 m
  cv::Mat drawn;
  board->draw(cv::Size(spec.squares_x * k, spec.squares_y * k), drawn, 0, 1);
  const double texel = spec.square_length / k;
  const double w = spec.squares_x * spec.square_length, h = spec.squares_y * spec.square_length;
  // Board frame: centred, x right, y up as drawn; the texture's rim is k texels.
  const PlaneTexture texture = make_plane_texture(printed_marker(drawn, k), texel,
                                                  {-0.5 * w - k * texel, 0.5 * h + k * texel, 0},
                                                  Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY(), kPaperGrey);

  const CameraCalibration truth = synthetic_calibration();
  SyntheticOptions o;
  o.noise_sigma = 1.0;
  SyntheticCamera camera(truth, default_marker_layout(), SyntheticScript{}, o);
  CharucoCalibrator calibrator(spec);
  int view = 0;
  for (double ax : {-0.5, 0.0, 0.5})
    for (double ay : {-0.45, 0.0, 0.45})
      for (double dist : {0.35, 0.5}) {
        // Camera at `dist` looking at the board, from directions tilted about x and y.
        const Eigen::Matrix3d R = (Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(ay + 0.1 * view, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(0.3 * std::sin(view), Eigen::Vector3d::UnitZ()))
                                      .toRotationMatrix();
        Pose T_board_camera = Pose::Identity();
        // A camera looking down -z of the board: its z axis is -board z.
        T_board_camera.linear() = R * Eigen::Vector3d(1, -1, -1).asDiagonal();
        T_board_camera.translation() = R * Eigen::Vector3d(0.02 * std::cos(view), 0.02 * std::sin(view), dist);
        const cv::Mat image = camera.render_textures(T_board_camera, {{&texture, Pose::Identity()}}, view);
        calibrator.add_view(image, "view " + std::to_string(view));
        ++view;
      }
  ASSERT_GE(calibrator.views(), 12);
  const CameraCalibration c = calibrator.calibrate("synthetic views");
  std::printf("charuco: %d views, rms %.3f px, fx %.2f fy %.2f (truth %.1f), cx %.2f cy %.2f\n", calibrator.views(),
              c.avg_reprojection_error, c.fx(), c.fy(), truth.fx(), c.cx(), c.cy());
  EXPECT_NEAR(c.fx(), truth.fx(), 0.01 * truth.fx());
  EXPECT_NEAR(c.fy(), truth.fy(), 0.01 * truth.fy());
  EXPECT_NEAR(c.cx(), truth.cx(), 10.0);
  EXPECT_NEAR(c.cy(), truth.cy(), 10.0);
  EXPECT_LT(c.avg_reprojection_error, 1.0);
  EXPECT_EQ(c.image_width, 1280);
}

TEST(CharucoCalibration, TooFewViewsAndBadSpecsAreNamed) {
  CharucoBoardSpec spec;
  CharucoCalibrator calibrator(spec);
  EXPECT_THROW(calibrator.calibrate("frames/"), InputError);
  spec.marker_length = 0.05;
  try {
    make_charuco_board(spec);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--marker-length"), std::string::npos);
  }
  spec = CharucoBoardSpec{};
  spec.dictionary = "DICT_NOPE";
  EXPECT_THROW(make_charuco_board(spec), InputError);
}
