// The registration maths: clip_from_camera reproduces OpenCV's pinhole
// projection pixel for pixel, depth spans [0, 1] over [near, far], and the
// view inverts T_world_camera.
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "render/projection.hpp"
#include "render/tests/render_test_support.hpp"

namespace arfluid::render {
namespace {

TEST(Projection, MatchesOpenCvProjectPoints) {
  const auto calib = testing::test_calibration(640, 480);
  // Above the origin looking down (camera z along world -z), slightly tilted.
  const Pose T_world_camera = make_pose(0.05, -0.02, 0.6, 0.1, 0.99, 0.05, 0.0);
  const Eigen::Matrix4f clip_from_world = clip_from_camera(calib, {}) * camera_from_world(T_world_camera);

  std::vector<cv::Point3d> world;
  for (double x : {-0.1, 0.0, 0.07})
    for (double y : {-0.05, 0.02})
      for (double z : {-0.3, 0.0, 0.2}) world.emplace_back(x, y, z);
  const Pose T_camera_world = T_world_camera.inverse();
  cv::Mat R(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = T_camera_world.linear()(r, c);
  cv::Mat rvec, tvec;
  cv::Rodrigues(R, rvec);
  const Eigen::Vector3d t = T_camera_world.translation();
  tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(world, rvec, tvec, cv::Mat(calib.camera_matrix), calib.distortion, pixels);

  int in_front = 0;
  for (std::size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector3d p(world[i].x, world[i].y, world[i].z);
    if ((T_camera_world * p).z() <= 0) continue;
    ++in_front;
    const Eigen::Vector3d px = project_to_pixel(clip_from_world, p, calib.image_width, calib.image_height);
    EXPECT_NEAR(px.x(), pixels[i].x, 1e-3) << i;
    EXPECT_NEAR(px.y(), pixels[i].y, 1e-3) << i;
  }
  EXPECT_GT(in_front, 10);
}

TEST(Projection, DepthIsZeroAtNearAndOneAtFar) {
  const auto calib = testing::test_calibration();
  const DepthRange depth{0.05f, 4.0f};
  const Eigen::Matrix4f P = clip_from_camera(calib, depth);
  const auto ndc_z = [&](double z) {
    const Eigen::Vector4d c = P.cast<double>() * Eigen::Vector4d(0.01, -0.02, z, 1.0);
    return c.z() / c.w();
  };
  EXPECT_NEAR(ndc_z(0.05), 0.0, 1e-6);
  EXPECT_NEAR(ndc_z(4.0), 1.0, 1e-6);
  EXPECT_LT(ndc_z(0.5), ndc_z(1.0));  // farther is deeper: LESS depth test keeps the nearest
}

TEST(Projection, AxesAreNotFlipped) {
  // OpenCV camera x right, y down map to Vulkan NDC x right, y down (top-left is -1,-1).
  const auto calib = testing::test_calibration();
  const Eigen::Matrix4f P = clip_from_camera(calib, {});
  const auto ndc = [&](double x, double y) {
    const Eigen::Vector4d c = P.cast<double>() * Eigen::Vector4d(x, y, 1.0, 1.0);
    return Eigen::Vector2d(c.x() / c.w(), c.y() / c.w());
  };
  EXPECT_GT(ndc(0.1, 0).x(), ndc(0, 0).x());
  EXPECT_GT(ndc(0, 0.1).y(), ndc(0, 0).y());
  // The principal point's pixel centre lands on its NDC position.
  const Eigen::Vector2d c = ndc(0, 0);
  EXPECT_NEAR((c.x() + 1) * 0.5 * calib.image_width - 0.5, calib.cx(), 1e-4);
  EXPECT_NEAR((c.y() + 1) * 0.5 * calib.image_height - 0.5, calib.cy(), 1e-4);
}

TEST(Projection, ViewInvertsCameraPose) {
  const Pose T_world_camera = make_pose(0.3, 0.1, 0.8, 0.7, -0.1, 0.7, 0.05);
  const Eigen::Matrix4f V = camera_from_world(T_world_camera);
  const Eigen::Vector3d p_camera(0.02, -0.04, 0.6);
  const Eigen::Vector3d p_world = T_world_camera * p_camera;
  const Eigen::Vector4f back = V * p_world.cast<float>().homogeneous();
  EXPECT_NEAR((back.head<3>().cast<double>() - p_camera).norm(), 0.0, 1e-5);
}

}  // namespace
}  // namespace arfluid::render
