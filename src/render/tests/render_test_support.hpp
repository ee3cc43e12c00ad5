// Shared by the renderer's tests: a calibration, offscreen renderer settings
// with validation required, sphere meshes as liquid input, and the image
// metrics the comparisons use (mean absolute error, SSIM).
#pragma once

#include <cmath>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/calibration.hpp"
#include "render/renderer.hpp"
#include "render/scene.hpp"
#include "render/shapes.hpp"

namespace arfluid::render::testing {

// A camera with unequal focal lengths and an off-centre principal point, so
// that registration errors in either axis show.
inline capture::CameraCalibration test_calibration(int width = 320, int height = 240) {
  capture::CameraCalibration c;
  c.image_width = width;
  c.image_height = height;
  const double s = width / 320.0;
  c.camera_matrix = cv::Matx33d(300.0 * s, 0, 163.3 * s, 0, 290.0 * s, 117.6 * s, 0, 0, 1);
  c.distortion = {0, 0, 0, 0, 0};
  return c;
}

inline RendererConfig offscreen_config() {
  RendererConfig cfg;
  cfg.validation = Validation::kRequired;
  cfg.read_back = true;
  return cfg;
}

// A sphere mesh moved to `centre` (world), as a liquid mesh would arrive.
inline TriangleMesh sphere_at(const Eigen::Vector3f& centre, float radius, int stacks, int slices) {
  TriangleMesh m = make_uv_sphere(radius, stacks, slices);
  for (auto& p : m.positions) p += centre;
  return m;
}

inline MeshView view_of(const TriangleMesh& m) { return {m.positions, m.normals, m.indices}; }

// Mean absolute difference over all channels, in units of 1/255.
inline double mean_abs_error(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3.0;
}

// Structural similarity (Wang et al. 2004) of the luma of two 8-bit BGR images:
// 11x11 Gaussian window, sigma 1.5, K1 = 0.01, K2 = 0.03; the mean SSIM map.
inline double ssim(const cv::Mat& a_bgr, const cv::Mat& b_bgr) {
  cv::Mat a, b;
  cv::cvtColor(a_bgr, a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(b_bgr, b, cv::COLOR_BGR2GRAY);
  a.convertTo(a, CV_64F);
  b.convertTo(b, CV_64F);
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
  const cv::Size win(11, 11);
  cv::Mat mu_a, mu_b, aa, bb, ab;
  cv::GaussianBlur(a, mu_a, win, 1.5);
  cv::GaussianBlur(b, mu_b, win, 1.5);
  cv::GaussianBlur(a.mul(a), aa, win, 1.5);
  cv::GaussianBlur(b.mul(b), bb, win, 1.5);
  cv::GaussianBlur(a.mul(b), ab, win, 1.5);
  const cv::Mat mu_aa = mu_a.mul(mu_a), mu_bb = mu_b.mul(mu_b), mu_ab = mu_a.mul(mu_b);
  const cv::Mat var_a = aa - mu_aa, var_b = bb - mu_bb, cov = ab - mu_ab;
  cv::Mat num = (2 * mu_ab + c1).mul(2 * cov + c2);
  cv::Mat den = (mu_aa + mu_bb + c1).mul(var_a + var_b + c2);
  cv::Mat map;
  cv::divide(num, den, map);
  return cv::mean(map)[0];
}

}  // namespace arfluid::render::testing
