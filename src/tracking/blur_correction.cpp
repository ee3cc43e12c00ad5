#include "tracking/blur_correction.hpp"

#include <cmath>

namespace arfluid::tracking {

std::vector<cv::Point2f> undo_blur_widening(const std::vector<cv::Point2f>& c, const std::vector<cv::Point2f>& motion,
                                            double rate) {
  if (c.size() != 4 || motion.size() != 4) return c;
  const cv::Point2d centre = 0.25 * (cv::Point2d(c[0]) + cv::Point2d(c[1]) + cv::Point2d(c[2]) + cv::Point2d(c[3]));
  cv::Point2d point[4], dir[4];
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d a(c[i]), b(c[(i + 1) % 4]);
    const double len = cv::norm(b - a);
    if (len < 1e-6) return c;
    dir[i] = (b - a) / len;
    cv::Point2d n(dir[i].y, -dir[i].x);
    if (n.dot(0.5 * (a + b) - centre) < 0) n = -n;  // outward
    const cv::Point2d d = 0.5 * (cv::Point2d(motion[i]) + cv::Point2d(motion[(i + 1) % 4]));
    point[i] = a - rate * std::abs(n.dot(d)) * n;
  }
  std::vector<cv::Point2f> out(4);
  for (int i = 0; i < 4; ++i) {
    // Corner i joins edge i-1 and edge i: point[j] + s dir[j] = point[i] + u dir[i].
    const int j = (i + 3) % 4;
    const double den = dir[j].x * dir[i].y - dir[j].y * dir[i].x;
    if (std::abs(den) < 1e-9) return c;
    const cv::Point2d w = point[i] - point[j];
    const double s = (w.x * dir[i].y - w.y * dir[i].x) / den;
    out[i] = cv::Point2f(point[j] + s * dir[j]);
  }
  return out;
}

}  // namespace arfluid::tracking
