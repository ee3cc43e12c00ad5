// Tracking through motion blur (1/60 s exposure), scored as `arfluid bench
// track` scores it (track_evaluation.hpp), beside plain OpenCV aruco on the
// same frames: the blur correction of a quad, a blurred frame's pose centred
// on the frame's time, the far fronto-parallel tool, the stirred tool.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

#include "capture/synthetic_camera.hpp"
#include "tracking/bench/sequence_bench.hpp"
#include "tracking/blur_correction.hpp"
#include "tracking/marker_detector.hpp"

using namespace arfluid;
using namespace arfluid::tracking;

TEST(BlurCorrection, MovesEachEdgeInByItsShareOfTheMotion) {
  // A 100 px square moving 40 px along x: its left and right edges come in
  // by rate * 40, its top and bottom stay.
  const std::vector<cv::Point2f> quad = {{100, 100}, {200, 100}, {200, 200}, {100, 200}};
  const std::vector<cv::Point2f> motion(4, cv::Point2f(40, 0));
  const auto out = undo_blur_widening(quad, motion, 0.25);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_NEAR(out[0].x, 110, 1e-3);
  EXPECT_NEAR(out[1].x, 190, 1e-3);
  EXPECT_NEAR(out[0].y, 100, 1e-3);
  EXPECT_NEAR(out[2].y, 200, 1e-3);
  // No motion, no change; a degenerate quad is returned as it is.
  EXPECT_EQ(undo_blur_widening(quad, std::vector<cv::Point2f>(4, cv::Point2f(0, 0))), quad);
  const std::vector<cv::Point2f> point(4, cv::Point2f(5, 5));
  EXPECT_EQ(undo_blur_widening(point, motion), point);
}

TEST(BlurTracking, ABlurredMarkerIsFoundWhereItIsMidExposure) {
  // The tool crosses the table beside the board at 0.6 m/s (no rotation):
  // its blurred image, found by the blur pass, centres on its place at the
  // frame's time, not at either end of the exposure (5 mm away).
  capture::SyntheticScript s = capture::SyntheticScript::preset("still", "test");
  s.tool_tilt_x_rad = s.tool_tilt_y_rad = 0;
  s.tool_centre = {0.21, 0.0, 0.05};
  s.tool_amplitude = {0.1, 0, 0};
  s.tool_hz = {0.6 / (2 * 3.14159265358979 * 0.1), 0, 0};  // 0.6 m/s through the centre at t = 0
  capture::SyntheticOptions o;
  o.noise_sigma = 2;
  const capture::SyntheticCamera camera(capture::synthetic_calibration(), capture::default_marker_layout(), s, o);
  const MarkerDetector detector(capture::synthetic_calibration(), capture::default_marker_layout());
  const cv::Mat grey = to_grey(camera.render_at(0.0, 0));
  const auto corners = detector.find_tool_in(grey, cv::Rect(0, 0, grey.cols, grey.rows));
  ASSERT_TRUE(corners) << "the blur pass misses a marker smeared by a fifth of its size";
  const Pose T_camera_tool = s.T_world_camera(0).inverse() * s.T_world_tool(0);
  const Eigen::Vector3d c = T_camera_tool.translation();
  const cv::Point2f truth(static_cast<float>(900 * c.x() / c.z() + 639.5), static_cast<float>(900 * c.y() / c.z() + 359.5));
  const cv::Point2f centre = 0.25f * ((*corners)[0] + (*corners)[1] + (*corners)[2] + (*corners)[3]);
  const double blur_px = 900 * 0.6 / 60 / c.z();
  std::printf("blurred marker: centre %.2f px from the mid-exposure truth (blur %.1f px)\n", cv::norm(centre - truth), blur_px);
  EXPECT_LT(cv::norm(centre - truth), 0.1 * blur_px);
}

TEST(BlurTracking, FarFrontoParallelToolIsFoundWithoutFlips) {
  SequenceOptions o;
  o.input = "synthetic:far";  // the whole 5 s script
  const Sequence s = run_sequence(o);
  const int n = static_cast<int>(s.truth.size());
  const TrackScore raw = score(s.truth, s.raw, 0, n), filtered = score(s.truth, s.filtered, 0, n),
                   plain = score(s.truth, s.plain, 0, n);
  int board_found = 0;
  for (const auto& camera : s.raw.camera) board_found += camera.has_value();
  const double board_share = static_cast<double>(board_found) / n;
  std::printf("far tool: found %.3f (plain OpenCV %.3f); filtered median %.2f mm p95 %.2f mm, flips %d raw %d; board found %.3f\n",
              raw.found_share, plain.found_share, filtered.t_p50_mm, filtered.t_p95_mm, filtered.flips, raw.flips, board_share);
  EXPECT_GE(raw.found_share, 0.98);
  // The board 0.85 m away (46 px markers) in every frame, not in two of three.
  EXPECT_GE(board_share, 0.98);
  EXPECT_EQ(filtered.flips, 0);
  EXPECT_LE(filtered.t_p50_mm, 3.0);
  EXPECT_LE(filtered.t_p95_mm, 10.0);
  // The filter no worse than the raw poses over any second, within 10 %
  // (the floor, trailing_error_smoother, scores 1.21 here; the filter with
  // the detector's R as given scored 2.16).
  const double worst = worst_window_ratio(s.truth, s.filtered, s.raw, static_cast<int>(s.fps));
  std::printf("far worst 1 s window filtered / raw: %.3f\n", worst);
  EXPECT_LE(worst, 1.10);
}

// The whole stir script (6.5 s): slow, 2 s of stirring at 1.06 m/s through
// 1/60 s exposures (a 40 px smear on a 110 px marker), still, hidden 1 s,
// back; through the exact lens and through a webcam-like one (barrel
// distortion k1 = -0.25, the calibration the camera films through and the
// tracker is given). The targets for found share, flips and the
// filtered median / p95 hold (the blur fit measures the smeared marker); the
// worst one-second window of filtered against raw is within 5 % (1.017 and
// 1.028; its floor 1.098 and 1.050, see track_evaluation.hpp; 1.07 and 1.09
// before the tool filter learned its R's scale).
class StirThroughLens : public ::testing::TestWithParam<const char*> {};

TEST_P(StirThroughLens, StirredToolIsFoundMoreOftenThanByPlainOpenCV) {
  SequenceOptions o;
  o.input = "synthetic:stir";
  if (*GetParam() != '\0') o.calib = std::string(ARFLUID_SOURCE_DIR) + "/" + GetParam();
  const Sequence s = run_sequence(o);
  std::printf("lens: %s\n", o.calib.empty() ? "exact" : o.calib.c_str());
  const int n = static_cast<int>(s.truth.size());
  const int a = static_cast<int>(s.script.stir_from_s * s.fps), b = static_cast<int>(s.script.stir_to_s * s.fps);
  const TrackScore raw = score(s.truth, s.raw, 0, n), plain = score(s.truth, s.plain, 0, n);
  const TrackScore raw_stir = score(s.truth, s.raw, a, b), plain_stir = score(s.truth, s.plain, a, b);
  std::printf("stir: found %.3f (plain %.3f); while stirring %.3f (plain %.3f, target 0.98); board %.2f mm %.3f deg\n",
              raw.found_share, plain.found_share, raw_stir.found_share, plain_stir.found_share, raw.camera_t_p50_mm,
              raw.camera_rot_p50_deg);
  const TrackScore filtered = score(s.truth, s.filtered, 0, n), filtered_stir = score(s.truth, s.filtered, a, b);
  const double worst = worst_window_ratio(s.truth, s.filtered, s.raw, static_cast<int>(s.fps));
  std::printf("stir filtered: found %.3f (stirring %.3f), median %.2f mm, p95 %.2f mm, flips %d; worst 1 s window %.3f\n",
              filtered.found_share, filtered_stir.found_share, filtered.t_p50_mm, filtered.t_p95_mm, filtered.flips, worst);
  EXPECT_LE(worst, 1.05);
  EXPECT_GE(raw.found_share, plain.found_share);
  EXPECT_GT(raw_stir.found_share, plain_stir.found_share);
  EXPECT_GE(raw_stir.found_share, 0.98);
  EXPECT_GE(filtered.found_share, 0.98);
  EXPECT_EQ(filtered.flips, 0);
  EXPECT_LE(filtered.t_p50_mm, 3.0);
  EXPECT_LE(filtered.t_p95_mm, 10.0);
  // The world board while the camera pans and the hand passes over it.
  EXPECT_LE(raw.camera_rot_p50_deg, 0.3);
  EXPECT_LE(raw.camera_t_p50_mm, 2.0);
  // Back within 2 frames after the 1 s occlusion.
  int checked = 0;
  for (int i = 1; i < n; ++i)
    if (s.truth[i].tool_visible && !s.truth[i - 1].tool_visible) {
      EXPECT_GE(frames_to_reacquire(s.truth, s.filtered, i), 0);
      EXPECT_LE(frames_to_reacquire(s.truth, s.filtered, i), 2);
      ++checked;
    }
  EXPECT_EQ(checked, 1);
}

INSTANTIATE_TEST_SUITE_P(BlurTracking, StirThroughLens,
                         ::testing::Values("", "calib/synthetic_1280x720_distorted.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(*info.param == '\0' ? "ExactLens" : "DistortedLens");
                         });
