// The synthetic camera's hard conditions: motion blur integrated over the
// exposure, the hand that holds the tool, the light, the stirring and far
// scripts, and a lens with distortion from a calibration.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "capture/hand_occluder.hpp"
#include "capture/synthetic_camera.hpp"

using namespace arfluid;
using namespace arfluid::capture;

namespace {

SyntheticCamera camera(const std::string& preset, double exposure_s, double noise = 0.0) {
  SyntheticOptions o;
  o.noise_sigma = noise;
  o.exposure_s = exposure_s;
  return SyntheticCamera(synthetic_calibration(), default_marker_layout(), SyntheticScript::preset(preset, "test"), o);
}

struct Peaks {
  double speed = 0, angular_deg = 0;
};

Peaks peaks(const SyntheticScript& s, double from, double to) {
  Peaks p;
  const double h = 1e-4;
  for (double t = from; t < to; t += 1e-3) {
    const Pose a = s.T_world_tool(t), b = s.T_world_tool(t + h);
    p.speed = std::max(p.speed, (b.translation() - a.translation()).norm() / h);
    p.angular_deg = std::max(p.angular_deg, rotation_angle_between(a, b) / h * 180.0 / std::numbers::pi);
  }
  return p;
}

// Gradient energy (sum of squared Sobel responses) over the image: blur
// spreads each edge's step over more pixels and lowers it.
double sharpness(const cv::Mat& bgr) {
  cv::Mat grey, gx, gy;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Sobel(grey, gx, CV_32F, 1, 0);
  cv::Sobel(grey, gy, CV_32F, 0, 1);
  return gx.dot(gx) + gy.dot(gy);
}

}  // namespace

TEST(HardCamera, StirScriptIsFastEnough) {
  const SyntheticScript s = SyntheticScript::preset("stir", "test");
  const Peaks p = peaks(s, s.stir_from_s, s.stir_to_s);
  std::printf("stir: peak %.2f m/s, %.0f deg/s\n", p.speed, p.angular_deg);
  EXPECT_GE(p.speed, 1.0);
  EXPECT_GE(p.angular_deg, 400.0);
  EXPECT_FALSE(s.tool_visible(4.5));  // the 1 s occlusion
  EXPECT_TRUE(s.tool_visible(5.0));
  // Continuous at the window's ends (ramped): no jump between two close instants.
  for (double t : {s.stir_from_s, s.stir_to_s})
    EXPECT_LT((s.T_world_tool(t + 1e-4).translation() - s.T_world_tool(t - 1e-4).translation()).norm(), 1e-3);
}

TEST(HardCamera, FarToolFacesTheCamera) {
  const SyntheticScript s = SyntheticScript::preset("far", "test");
  for (double t = 0; t < 5; t += 0.25) {
    const Eigen::Vector3d to_camera = (s.T_world_camera(t).translation() - s.T_world_tool(t).translation()).normalized();
    const double tilt = std::acos(std::clamp(s.T_world_tool(t).linear().col(2).dot(to_camera), -1.0, 1.0));
    EXPECT_LT(tilt * 180.0 / std::numbers::pi, 6.0) << "t = " << t;
    EXPECT_GT((s.T_world_camera(t).translation() - s.T_world_tool(t).translation()).norm(), 0.8);
  }
}

TEST(HardCamera, MotionBlurGrowsWithSpeedAndExposure) {
  const SyntheticCamera blurred = camera("stir", 1.0 / 60), sharp = camera("stir", 0.0);
  const double t_fast = 2.0, t_still = 3.6;
  const auto [board_fast, tool_fast] = blurred.sub_exposures(t_fast);
  EXPECT_GE(tool_fast, 16) << "a 1 m/s tool moves ~40 px in 1/60 s";
  EXPECT_EQ(blurred.options().max_sub_exposures, 32);
  EXPECT_LE(board_fast, 4) << "the camera pans slowly";
  EXPECT_EQ(sharp.sub_exposures(t_fast), std::make_pair(1, 1));
  // The blurred frame has fewer sharp edges than the instantaneous one, and
  // the still moment is all but the same in both.
  const cv::Mat a = blurred.render_at(t_fast, 1), b = sharp.render_at(t_fast, 1);
  EXPECT_LT(sharpness(a), 0.92 * sharpness(b));
  const cv::Mat c = blurred.render_at(t_still, 1), d = sharp.render_at(t_still, 1);
  cv::Mat diff;
  cv::absdiff(c, d, diff);
  EXPECT_LT(cv::mean(diff)[0], 1.0);
}

TEST(HardCamera, HandAndLightAndVisibleFraction) {
  SyntheticCamera cam = camera("stir", 1.0 / 60, 2.0);
  const SyntheticScript& s = cam.script();
  EXPECT_TRUE(s.hand);
  EXPECT_NEAR(s.light_gain(0.0), 1.0, 1e-12);
  EXPECT_NEAR(s.light_gain(1.0 / (2 * s.light_dim_hz)), 1.0 - s.light_dim_depth, 1e-9);
  // The thumb rests on the card's margin: the marker is whole in view at the start.
  EXPECT_NEAR(cam.tool_visible_fraction(0.0), 1.0, 0.02);
  EXPECT_EQ(cam.tool_visible_fraction(4.5), 0.0);  // hidden
  // The hand is drawn: skin-grey pixels next to the card.
  const cv::Mat f = cam.render_at(0.0, 0);
  cv::Mat grey, skin;
  cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
  cv::inRange(grey, kSkinGrey - 8, kSkinGrey + 8, skin);
  EXPECT_GT(cv::countNonZero(skin), 5000);
  // Far off the image, none of the marker is seen.
  SyntheticScript away = s;
  away.tool_centre = {2.0, 0.0, 0.08};
  const SyntheticCamera off(synthetic_calibration(), default_marker_layout(), away, SyntheticOptions{});
  EXPECT_EQ(off.tool_visible_fraction(0.0), 0.0);
}

TEST(HardCamera, FilmsThroughACalibrationsDistortion) {
  SourceOptions o;
  o.frames = 1;
  o.noise_sigma = 0;
  CameraCalibration c = synthetic_calibration();
  c.distortion = {-0.25, 0.08, 0.0, 0.0, 0.0};
  o.calibration = c;
  auto distorted = open_source(o);
  o.calibration.reset();
  auto exact = open_source(o);
  const cv::Mat a = distorted->grab()->value.bgr, b = exact->grab()->value.bgr;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  EXPECT_GT(cv::mean(diff)[0], 1.0);  // the board bends inward
}
