// Whole scenes compared with committed reference images (tests/reference/*.png)
// by SSIM and by the mean and 99th percentile of the absolute difference —
// never a count of pixels within a tolerance. The scenes cover every layer:
// camera image, water, filled and wireframe solids, tank walls, marker axes
// and the overlay.
//
// ARFLUID_UPDATE_REFERENCES=1 rewrites the references (after a deliberate
// change of the look; inspect them before committing).
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/renderer.hpp"
#include "render/tests/render_test_support.hpp"

namespace arfluid::render {
namespace {

namespace fs = std::filesystem;

fs::path reference_dir() {
  const char* src = std::getenv("ARFLUID_SOURCE_DIR");
  return fs::path(src ? src : ".") / "src/render/tests/reference";
}

// A camera image with structure everywhere (so refraction and misregistration show):
// a smooth colour gradient under a checkerboard of 20 px squares.
cv::Mat camera_image(const capture::CameraCalibration& c) {
  cv::Mat img(c.image_height, c.image_width, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const bool dark = ((x / 20) + (y / 20)) % 2;
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(60 + 120 * x / img.cols),
                                          static_cast<uchar>(dark ? 70 : 170),
                                          static_cast<uchar>(200 - 120 * y / img.rows));
    }
  return img;
}

Pose board_camera(double dx = 0.0) {
  // 0.5 m above and in front of the board, looking down at it at about 45 degrees.
  return look_at_camera(Eigen::Vector3d(dx, -0.35, 0.35), Eigen::Vector3d(0, 0, 0.03));
}

struct Scene {
  capture::CameraCalibration calib = testing::test_calibration();
  cv::Mat camera = camera_image(calib);
  TriangleMesh liquid = testing::sphere_at({0.02f, 0.0f, 0.04f}, 0.05f, 32, 64);
  Solid solids[2] = {
      make_solid(sim::SolidType::box, 0.0f, {0.02f, 0.03f, 0.02f}, 0.0f, make_pose(-0.07, 0.02, 0.03, 0.92, 0.0, 0.0, 0.38)),
      make_solid(sim::SolidType::capsule, 0.015f, Eigen::Vector3f::Zero(), 0.03f, make_pose(0.08, 0.05, 0.05, 0.92, 0.38, 0.0, 0.0))};
  Pose marker = make_pose(-0.1, -0.08, 0.0, 1, 0, 0, 0);

  FrameInputs inputs(const Pose& T_world_camera, SolidStyle style, std::string_view overlay) const {
    FrameInputs in;
    in.background = &camera;
    in.T_world_camera = T_world_camera;
    in.liquid = testing::view_of(liquid);
    in.solids = solids;
    in.solid_style = style;
    in.tank = Tank{{-0.12f, -0.1f, 0.0f}, {0.12f, 0.1f, 0.09f}};
    in.axes = {&marker, 1};
    in.axis_length_m = 0.04f;
    in.overlay = overlay;
    return in;
  }
};

struct Difference {
  double ssim, mean, p99;
};

Difference compare(const cv::Mat& got, const cv::Mat& want) {
  cv::Mat diff, gray;
  cv::absdiff(got, want, diff);
  cv::transform(diff, gray, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
  gray.convertTo(gray, CV_8U);
  int hist[256] = {};
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x) ++hist[gray.at<uchar>(y, x)];
  const long total = static_cast<long>(gray.total());
  long seen = 0;
  int p99 = 0;
  while (p99 < 255 && (seen += hist[p99]) < total * 99 / 100) ++p99;
  return {testing::ssim(got, want), testing::mean_abs_error(got, want), static_cast<double>(p99)};
}

// Thresholds: same scene on another CPU's LLVM code generation differs by
// rounding at edges; a misregistered or wrongly shaded scene does not pass.
bool similar(const Difference& d) { return d.ssim >= 0.97 && d.mean <= 2.0 && d.p99 <= 16.0; }

void check_against_reference(const cv::Mat& got, const std::string& name) {
  const fs::path path = reference_dir() / (name + ".png");
  if (const char* update = std::getenv("ARFLUID_UPDATE_REFERENCES"); update && std::string(update) == "1") {
    fs::create_directories(path.parent_path());
    ASSERT_TRUE(cv::imwrite(path.string(), got)) << path;
  }
  const cv::Mat want = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(want.empty()) << "reference image " << path << " is missing (ARFLUID_UPDATE_REFERENCES=1 makes it)";
  ASSERT_EQ(want.size(), got.size());
  const Difference d = compare(got, want);
  EXPECT_TRUE(similar(d)) << name << ": SSIM " << d.ssim << ", mean |diff| " << d.mean << ", p99 " << d.p99;
}

TEST(RendererReference, FilledSolidsWithOverlay) {
  const Scene scene;
  Renderer renderer(scene.calib, testing::offscreen_config());
  renderer.render(scene.inputs(board_camera(), SolidStyle::kFilled, "FPS 59.9  SIM 120 HZ\nLATENCY 21.3 MS\nTRACKING OK"));
  cv::Mat out;
  renderer.read_frame(out);
  check_against_reference(out, "filled_overlay");
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(RendererReference, WireframeSolids) {
  const Scene scene;
  Renderer renderer(scene.calib, testing::offscreen_config());
  renderer.render(scene.inputs(board_camera(), SolidStyle::kFilledAndWireframe, ""));
  cv::Mat out;
  renderer.read_frame(out);
  check_against_reference(out, "wireframe");
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(RendererReference, MetricRejectsAMisregisteredScene) {
  // The same scene with the camera 1 cm to the side must not pass as the reference.
  const Scene scene;
  Renderer renderer(scene.calib, testing::offscreen_config());
  renderer.render(scene.inputs(board_camera(), SolidStyle::kFilledAndWireframe, ""));
  cv::Mat reference;
  renderer.read_frame(reference);
  renderer.render(scene.inputs(board_camera(0.01), SolidStyle::kFilledAndWireframe, ""));
  cv::Mat moved;
  renderer.read_frame(moved);
  EXPECT_TRUE(similar(compare(reference, reference)));
  EXPECT_FALSE(similar(compare(moved, reference)));
}

}  // namespace
}  // namespace arfluid::render
