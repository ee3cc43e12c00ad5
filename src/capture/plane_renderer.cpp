#include "capture/plane_renderer.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace arfluid::capture {

namespace {
constexpr int kMipLevels = 5;  // 16-texel padding keeps 4 exact halvings
constexpr double kNearM = 0.01;
}  // namespace

PlaneTexture make_plane_texture(const cv::Mat& grey, double texel_m, const Eigen::Vector3d& origin,
                                const Eigen::Vector3d& axis_u, const Eigen::Vector3d& axis_v, int pad_value) {
  CV_Assert(grey.type() == CV_8UC1 && !grey.empty());
  PlaneTexture t;
  t.texel_m = texel_m;
  t.origin = origin;
  t.axis_u = axis_u.normalized();
  t.axis_v = axis_v.normalized();
  const int m = 1 << (kMipLevels - 1);
  cv::Mat level0;
  cv::copyMakeBorder(grey, level0, 0, (m - grey.rows % m) % m, 0, (m - grey.cols % m) % m, cv::BORDER_CONSTANT,
                     cv::Scalar(pad_value));
  t.levels.push_back(level0);
  for (int l = 1; l < kMipLevels; ++l) {
    cv::Mat half;
    cv::resize(t.levels.back(), half, cv::Size(t.levels.back().cols / 2, t.levels.back().rows / 2), 0, 0,
               cv::INTER_AREA);
    t.levels.push_back(half);
  }
  return t;
}

void draw_plane(cv::Mat& canvas, const Eigen::Matrix3d& K, const Pose& T_camera_body, const PlaneTexture& tex) {
  const cv::Mat& l0 = tex.levels.front();
  const double w_m = l0.cols * tex.texel_m, h_m = l0.rows * tex.texel_m;
  const Eigen::Vector3d corners_body[4] = {tex.origin, tex.origin + w_m * tex.axis_u,
                                           tex.origin + w_m * tex.axis_u + h_m * tex.axis_v,
                                           tex.origin + h_m * tex.axis_v};
  Eigen::Vector2d px[4];
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = T_camera_body * corners_body[i];
    if (c.z() < kNearM) return;
    px[i] = (K * c).hnormalized();
  }
  // Output pixels per level-0 texel along the most foreshortened edge.
  double ratio = 1e9;
  for (int i = 0; i < 4; ++i) {
    const int texels = (i % 2 == 0) ? l0.cols : l0.rows;
    ratio = std::min(ratio, (px[(i + 1) % 4] - px[i]).norm() / texels);
  }
  int level = ratio >= 1.0 ? 0 : static_cast<int>(std::floor(std::log2(1.0 / ratio)));
  level = std::clamp(level, 0, static_cast<int>(tex.levels.size()) - 1);
  const cv::Mat& src = tex.levels[level];
  const double s = tex.texel_m * (1 << level);

  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (const auto& p : px) {
    x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  }
  const cv::Rect roi = cv::Rect(cv::Point(static_cast<int>(std::floor(x0)) - 1, static_cast<int>(std::floor(y0)) - 1),
                                cv::Point(static_cast<int>(std::ceil(x1)) + 2, static_cast<int>(std::ceil(y1)) + 2)) &
                       cv::Rect(0, 0, canvas.cols, canvas.rows);
  if (roi.empty()) return;

  // Texel centre (i, j) is the body point origin + (i+0.5) s u + (j+0.5) s v.
  const Eigen::Matrix3d R = T_camera_body.linear();
  Eigen::Matrix3d M;
  M.col(0) = R * (s * tex.axis_u);
  M.col(1) = R * (s * tex.axis_v);
  M.col(2) = R * (tex.origin + 0.5 * s * (tex.axis_u + tex.axis_v)) + T_camera_body.translation();
  Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
  shift(0, 2) = -roi.x;
  shift(1, 2) = -roi.y;
  const Eigen::Matrix3d H = shift * K * M;
  cv::Matx33d Hcv;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv(r, c) = H(r, c);
  cv::Mat dst = canvas(roi);
  cv::warpPerspective(src, dst, Hcv, roi.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
}

cv::Mat printed_marker(const cv::Mat& marker_0_255, int rim_px) {
  cv::Mat printed;
  marker_0_255.convertTo(printed, CV_8U, (235.0 - 20.0) / 255.0, 20.0);
  cv::copyMakeBorder(printed, printed, rim_px, rim_px, rim_px, rim_px, cv::BORDER_CONSTANT, cv::Scalar(235));
  return printed;
}

}  // namespace arfluid::capture
