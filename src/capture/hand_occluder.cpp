#include "capture/hand_occluder.hpp"

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace arfluid::capture {

namespace {

constexpr double kNearM = 0.01;
constexpr int kArcPoints = 12;

ConvexPiece ellipse(const Eigen::Vector3d& centre, double ax, double ay) {
  ConvexPiece p;
  for (int i = 0; i < 2 * kArcPoints; ++i) {
    const double a = std::numbers::pi * i / kArcPoints;
    p.push_back(centre + Eigen::Vector3d(ax * std::cos(a), ay * std::sin(a), 0.0));
  }
  return p;
}

// A stadium from a to b of radius r, in the plane spanned by (b - a) and the tool's x-y plane.
ConvexPiece capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  const Eigen::Vector3d d = (b - a).normalized();
  Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(d);
  if (side.norm() < 1e-9) side = Eigen::Vector3d::UnitX();
  side.normalize();
  ConvexPiece p;
  for (int i = 0; i <= kArcPoints; ++i) {  // half circle round b, then round a
    const double t = std::numbers::pi * i / kArcPoints;
    p.push_back(b + r * (std::cos(t) * side + std::sin(t) * d));
  }
  for (int i = 0; i <= kArcPoints; ++i) {
    const double t = std::numbers::pi * i / kArcPoints;
    p.push_back(a + r * (-std::cos(t) * side - std::sin(t) * d));
  }
  return p;
}

bool project(const Eigen::Matrix3d& K, const Pose& T, const ConvexPiece& piece, std::vector<cv::Point2f>& out) {
  out.clear();
  for (const Eigen::Vector3d& x : piece) {
    const Eigen::Vector3d c = T * x;
    if (c.z() < kNearM) return false;
    const Eigen::Vector2d px = (K * c).hnormalized();
    out.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
  }
  return true;
}

}  // namespace

std::vector<ConvexPiece> hand_pieces(double marker_length, double card_half, double reach) {
  const double L = marker_length, lift = 0.004;
  const Eigen::Vector3d palm(0.0, -card_half - 0.45 * L, lift);
  // The thumb rests on the card's margin: at full reach its tip stops 0.05 L
  // short of the marker's lower edge (a hand holds a card by its rim).
  const Eigen::Vector3d thumb_root(0.36 * L, -card_half - 0.2 * L, lift + 0.001);
  const Eigen::Vector3d thumb_tip = thumb_root + Eigen::Vector3d(-0.08 * L, (0.1 + 0.12 * reach) * L, 0.0);
  return {capsule(palm, palm + Eigen::Vector3d(0.0, -5.0 * L, 2.0 * L), 0.65 * L),  // forearm, rising to the camera
          ellipse(palm, 0.8 * L, 0.55 * L),                                        // palm
          capsule(thumb_root, thumb_tip, 0.17 * L)};                               // thumb
}

std::vector<std::vector<cv::Point2f>> project_pieces(const Eigen::Matrix3d& K, const Pose& T_camera_tool,
                                                     const std::vector<ConvexPiece>& pieces) {
  std::vector<std::vector<cv::Point2f>> out;
  std::vector<cv::Point2f> px;
  for (const ConvexPiece& p : pieces)
    if (project(K, T_camera_tool, p, px)) out.push_back(px);
  return out;
}

void draw_pieces(cv::Mat& canvas, const Eigen::Matrix3d& K, const Pose& T_camera_tool,
                 const std::vector<ConvexPiece>& pieces, int grey) {
  constexpr int kShift = 4;  // sub-pixel vertices: 1/16 px
  for (const auto& outline : project_pieces(K, T_camera_tool, pieces)) {
    std::vector<cv::Point> pts;
    for (const cv::Point2f& p : outline)
      pts.emplace_back(static_cast<int>(std::lround(p.x * (1 << kShift))), static_cast<int>(std::lround(p.y * (1 << kShift))));
    cv::fillConvexPoly(canvas, pts, cv::Scalar(grey), cv::LINE_AA, kShift);
  }
}

}  // namespace arfluid::capture
