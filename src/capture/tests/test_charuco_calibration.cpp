// ChArUco calibration recovers the synthetic camera: the board (drawn by
// OpenCV) filmed by the synthetic camera from varied directions
// (`synthetic:charuco`) gives back its focal length within 1%.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "capture/charuco_calibration.hpp"
#include "capture/frame_source.hpp"
#include "capture/synthetic_camera.hpp"
#include "capture/synthetic_charuco.hpp"
#include "runtime/errors.hpp"

using namespace arfluid;
using namespace arfluid::capture;

TEST(CharucoCalibration, RecoversTheSyntheticFocalLength) {
  SourceOptions so;
  so.spec = "synthetic:charuco";
  so.charuco.squares_x = 8, so.charuco.squares_y = 6, so.charuco.square_length = 0.03, so.charuco.marker_length = 0.022;
  auto source = open_source(so);
  EXPECT_EQ(source->name(), "synthetic ChArUco views");
  const CameraCalibration truth = synthetic_calibration();
  CharucoCalibrator calibrator(so.charuco);
  int frames = 0;
  while (auto f = source->grab()) {
    EXPECT_EQ(f->frame_id, frames);
    calibrator.add_view(f->value.bgr, "view " + std::to_string(frames));
    ++frames;
  }
  EXPECT_EQ(frames, kDefaultCharucoViews);
  EXPECT_EQ(calibrator.views(), frames) << "every synthetic view shows the board";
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

// The views look at the board from varied directions (calibration needs
// them): the viewing axes of the first 18 spread over more than 0.8 rad.
TEST(CharucoCalibration, SyntheticViewsAreVaried) {
  const CharucoBoardSpec spec;
  const CameraCalibration calib = synthetic_calibration();
  double widest = 0;
  for (int i = 0; i < kDefaultCharucoViews; ++i)
    for (int j = 0; j < i; ++j) {
      const Eigen::Vector3d zi = charuco_view(spec, calib, i).linear().col(2);
      const Eigen::Vector3d zj = charuco_view(spec, calib, j).linear().col(2);
      widest = std::max(widest, std::acos(std::clamp(zi.dot(zj), -1.0, 1.0)));
    }
  EXPECT_GT(widest, 0.8);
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
