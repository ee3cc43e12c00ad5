// The renderer against what the calibration and poses say it must draw:
// registration of a known sphere, exact pass-through of the camera image
// (also undistorted), depth testing and face orientation, the overlay, and
// clear errors for bad input. All offscreen on whatever Vulkan device there
// is (lavapipe in CI), with the validation layer required and silent.
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "render/renderer.hpp"
#include "render/window.hpp"
#include "render/tests/render_test_support.hpp"
#include "runtime/errors.hpp"

namespace arfluid::render {
namespace {

using testing::offscreen_config;
using testing::test_calibration;

// A camera 0.6 m from the world origin, looking at it from above and aside,
// so the world is seen at an oblique angle (as a board on a table).
Pose oblique_camera() {
  return look_at_camera(Eigen::Vector3d(0.25, -0.45, 0.35), Eigen::Vector3d::Zero());
}

cv::Mat uniform_image(const capture::CameraCalibration& c, cv::Scalar bgr) {
  return cv::Mat(c.image_height, c.image_width, CV_8UC3, bgr);
}

// Pixels that differ from the uniform background by more than a few levels.
cv::Mat changed_mask(const cv::Mat& image, cv::Scalar background) {
  cv::Mat diff, gray, mask;
  cv::absdiff(image, background, diff);
  cv::transform(diff, gray, cv::Matx13f(1, 1, 1));
  cv::threshold(gray, mask, 12, 255, cv::THRESH_BINARY);
  mask.convertTo(mask, CV_8U);
  return mask;
}

// The exact outline of a sphere seen by a pinhole camera: the rim circle of
// the tangent cone from the camera centre, projected with OpenCV.
std::vector<cv::Point2f> sphere_outline(const capture::CameraCalibration& calib, const Pose& T_world_camera,
                                        const Eigen::Vector3d& centre_world, double radius) {
  const Pose T_camera_world = T_world_camera.inverse();
  const Eigen::Vector3d s = T_camera_world * centre_world;  // camera at the origin
  const double d = s.norm();
  const Eigen::Vector3d axis = -s / d;
  const Eigen::Vector3d rim_centre = s + axis * (radius * radius / d);
  const double rim_radius = radius * std::sqrt(1.0 - radius * radius / (d * d));
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  std::vector<cv::Point3d> rim;
  for (int i = 0; i < 720; ++i) {
    const double a = 2 * std::numbers::pi * i / 720.0;
    const Eigen::Vector3d p = rim_centre + rim_radius * (std::cos(a) * u + std::sin(a) * v);
    rim.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<cv::Point2d> px;
  cv::projectPoints(rim, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(calib.camera_matrix), cv::noArray(), px);
  return std::vector<cv::Point2f>(px.begin(), px.end());
}

struct Silhouette {
  cv::Point2d centroid;
  double radius;  // of the disc with the same area
};

Silhouette of_mask(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask, true);
  return {{m.m10 / m.m00, m.m01 / m.m00}, std::sqrt(m.m00 / std::numbers::pi)};
}

Silhouette of_outline(const std::vector<cv::Point2f>& outline) {
  const cv::Moments m = cv::moments(outline);
  return {{m.m10 / m.m00, m.m01 / m.m00}, std::sqrt(std::abs(m.m00) / std::numbers::pi)};
}

void expect_registered(const cv::Mat& mask, const std::vector<cv::Point2f>& outline) {
  const Silhouette got = of_mask(mask), want = of_outline(outline);
  EXPECT_NEAR(got.centroid.x, want.centroid.x, 1.0);
  EXPECT_NEAR(got.centroid.y, want.centroid.y, 1.0);
  EXPECT_NEAR(got.radius / want.radius, 1.0, 0.02) << "radius " << got.radius << " px, expected " << want.radius;
}

TEST(Renderer, LiquidSphereRendersWhereTheCalibrationProjectsIt) {
  const auto calib = test_calibration(640, 480);
  Renderer renderer(calib, offscreen_config());
  const Pose T_world_camera = oblique_camera();
  const cv::Scalar grey(128, 128, 128);
  const cv::Mat background = uniform_image(calib, grey);
  // Two spheres, one near the middle, one towards a corner of the image.
  for (const Eigen::Vector3d& centre : {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.1, 0.08, 0.03)}) {
    const double radius = 0.05;
    const TriangleMesh sphere = testing::sphere_at(centre.cast<float>(), static_cast<float>(radius), 64, 128);
    FrameInputs in;
    in.background = &background;
    in.T_world_camera = T_world_camera;
    in.liquid = testing::view_of(sphere);
    renderer.render(in);
    cv::Mat out;
    renderer.read_frame(out);
    expect_registered(changed_mask(out, grey), sphere_outline(calib, T_world_camera, centre, radius));
  }
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(Renderer, SolidSphereRendersWhereTheCalibrationProjectsIt) {
  const auto calib = test_calibration(640, 480);
  Renderer renderer(calib, offscreen_config());
  const Pose T_world_camera = oblique_camera();
  const Eigen::Vector3d centre(-0.06, 0.04, 0.02);
  const Solid ball = make_solid(sim::SolidType::sphere, 0.04f, Eigen::Vector3f::Zero(), 0.0f,
                                make_pose(centre, Eigen::Quaterniond(0.9, 0.1, 0.3, 0.2)));
  FrameInputs in;
  in.T_world_camera = T_world_camera;
  in.solids = {&ball, 1};
  renderer.render(in);
  cv::Mat out;
  renderer.read_frame(out);
  expect_registered(changed_mask(out, cv::Scalar(0, 0, 0)), sphere_outline(calib, T_world_camera, centre, 0.04));
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(Renderer, EmptySceneReproducesTheCameraImage) {
  const auto calib = test_calibration(640, 480);
  Renderer renderer(calib, offscreen_config());
  cv::Mat camera(calib.image_height, calib.image_width, CV_8UC3);
  cv::randu(camera, cv::Scalar::all(0), cv::Scalar::all(256));
  FrameInputs in;
  in.background = &camera;
  renderer.render(in);
  cv::Mat out;
  renderer.read_frame(out);
  ASSERT_EQ(out.size(), camera.size());
  EXPECT_LT(testing::mean_abs_error(out, camera), 1.0);
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(Renderer, DistortedCameraImageIsUndistortedOnce) {
  auto calib = test_calibration(640, 480);
  calib.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};
  Renderer renderer(calib, offscreen_config());
  cv::Mat camera(calib.image_height, calib.image_width, CV_8UC3);
  cv::randu(camera, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::GaussianBlur(camera, camera, cv::Size(5, 5), 1.5);
  FrameInputs in;
  in.background = &camera;
  renderer.render(in);
  cv::Mat out, expected;
  renderer.read_frame(out);
  cv::undistort(camera, expected, cv::Mat(calib.camera_matrix), calib.distortion);
  EXPECT_LT(testing::mean_abs_error(out, expected), 1.0);
  EXPECT_GT(testing::mean_abs_error(out, camera), 5.0);  // it really changed the image

  RendererConfig as_captured = offscreen_config();
  as_captured.undistort_background = false;
  Renderer raw(calib, as_captured);
  raw.render(in);
  raw.read_frame(out);
  EXPECT_LT(testing::mean_abs_error(out, camera), 1.0);
  EXPECT_EQ(renderer.stats().validation_messages + raw.stats().validation_messages, 0u);
}

TEST(Renderer, SolidInFrontHidesTheLiquidBehindIt) {
  const auto calib = test_calibration();
  Renderer renderer(calib, offscreen_config());
  const Pose T_world_camera = make_pose(0, 0, -0.5, 1, 0, 0, 0);  // camera looks along world +z
  const TriangleMesh sphere = testing::sphere_at({0, 0, 0}, 0.05f, 32, 64);
  Solid wall = make_solid(sim::SolidType::box, 0.0f, {0.2f, 0.2f, 0.01f}, 0.0f, Pose::Identity());
  FrameInputs in;
  in.T_world_camera = T_world_camera;
  in.liquid = testing::view_of(sphere);
  const std::vector<cv::Point> centre_px{{163, 118}};

  wall.t_world_solid = {0.0f, 0.0f, -0.2f};  // between camera and liquid
  in.solids = {&wall, 1};
  renderer.render(in);
  cv::Mat front;
  renderer.read_frame(front);
  wall.t_world_solid = {0.0f, 0.0f, 0.2f};  // behind the liquid
  renderer.render(in);
  cv::Mat behind;
  renderer.read_frame(behind);

  // In front: the centre pixel is the box's orange; behind: it is the liquid, not orange.
  const cv::Vec3b f = front.at<cv::Vec3b>(118, 163), b = behind.at<cv::Vec3b>(118, 163);
  EXPECT_GT(f[2], f[0] + 40) << "box colour expected in front";
  EXPECT_LT(b[2], b[0] + 30) << "liquid expected in front of the box behind it";
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(Renderer, SolidsShowTheirOutsideOnly) {
  // Back faces are culled: from inside a box nothing is drawn, from outside it is.
  const auto calib = test_calibration();
  Renderer renderer(calib, offscreen_config());
  const Solid box = make_solid(sim::SolidType::box, 0.0f, {0.3f, 0.3f, 0.3f}, 0.0f, Pose::Identity());
  FrameInputs in;
  in.solids = {&box, 1};
  in.T_world_camera = make_pose(0, 0, 0, 1, 0, 0, 0);  // inside
  renderer.render(in);
  cv::Mat inside;
  renderer.read_frame(inside);
  EXPECT_EQ(cv::countNonZero(changed_mask(inside, cv::Scalar(0, 0, 0))), 0);
  in.T_world_camera = make_pose(0, 0, -1.5, 1, 0, 0, 0);  // outside, looking at it
  renderer.render(in);
  cv::Mat outside;
  renderer.read_frame(outside);
  EXPECT_GT(cv::countNonZero(changed_mask(outside, cv::Scalar(0, 0, 0))), 1000);
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(Renderer, OverlayShowsTextInTheTopLeftCorner) {
  const auto calib = test_calibration();
  Renderer renderer(calib, offscreen_config());
  const cv::Scalar grey(100, 100, 100);
  const cv::Mat background = uniform_image(calib, grey);
  FrameInputs in;
  in.background = &background;
  in.overlay = "FPS 60.0\nSIM 120 HZ";
  renderer.render(in);
  cv::Mat out;
  renderer.read_frame(out);
  cv::Mat gray;
  cv::cvtColor(out, gray, cv::COLOR_BGR2GRAY);
  const cv::Rect panel(8, 8, 200, 40);
  EXPECT_GT(cv::countNonZero(gray(panel) > 250), 100);                        // white text
  EXPECT_GT(cv::countNonZero(gray(panel) < 60), 1000);                        // dimmed panel
  EXPECT_EQ(cv::countNonZero(gray(cv::Rect(0, 200, 320, 40)) != 100), 0);     // untouched below
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(Renderer, BadInputIsReportedClearly) {
  const auto calib = test_calibration();
  Renderer renderer(calib, offscreen_config());
  const cv::Mat wrong_size(100, 100, CV_8UC3, cv::Scalar::all(0));
  FrameInputs in;
  in.background = &wrong_size;
  try {
    renderer.render(in);
    FAIL() << "a background of the wrong size was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("100x100"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
  }
  TriangleMesh bad = testing::sphere_at({0, 0, 0}, 0.1f, 8, 8);
  bad.indices.back() = static_cast<std::uint32_t>(bad.positions.size());
  FrameInputs mesh_in;
  mesh_in.liquid = testing::view_of(bad);
  EXPECT_THROW(renderer.render(mesh_in), InputError);
  bad.normals.pop_back();
  mesh_in.liquid = testing::view_of(bad);
  EXPECT_THROW(renderer.render(mesh_in), InputError);
  // The renderer still works after refusing bad frames.
  renderer.render(FrameInputs{});
  cv::Mat out;
  renderer.read_frame(out);
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(Renderer, MissingShaderFileIsNamed) {
  RendererConfig cfg = offscreen_config();
  cfg.shader_dir = "/nonexistent/arfluid-shaders";
  try {
    Renderer renderer(test_calibration(), cfg);
    FAIL() << "renderer made without shaders";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/arfluid-shaders/surface.vert.spv"), std::string::npos)
        << e.what();
  }
}

TEST(Renderer, ValidationMessagesAreCounted) {
  // The zero counts asserted everywhere else mean something: a real misuse is seen.
  VulkanContext ctx(ContextConfig{Validation::kRequired, {}, {}});
  ASSERT_TRUE(ctx.validation_enabled());
  EXPECT_EQ(ctx.validation_messages(), 0u);
  VkBufferCreateInfo bad{};
  bad.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bad.size = 0;  // VUID-VkBufferCreateInfo-size-00912: size must be > 0
  bad.usage = VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  if (vkCreateBuffer(ctx.device(), &bad, nullptr, &buffer) == VK_SUCCESS) vkDestroyBuffer(ctx.device(), buffer, nullptr);
  EXPECT_GE(ctx.validation_messages(), 1u);
}

TEST(Renderer, WindowWithoutDisplayFailsWithAReason) {
  // What lets callers fall back to offscreen rendering with a clear message.
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  try {
    Window window(320, 240, "no display");
    FAIL() << "a window opened without a display";
  } catch (const WindowUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("display"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace arfluid::render
