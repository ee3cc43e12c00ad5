#include "capture/synthetic_camera.hpp"

#include <algorithm>

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/hand_occluder.hpp"
#include "runtime/time.hpp"

namespace arfluid::capture {

namespace {

constexpr int kTableGrey = 90;
constexpr double kPaperMarginM = 0.015;   // paper around the board's marker area
constexpr double kCardMarginM = 0.012;    // card around the tool marker
constexpr double kTargetTexelM = 0.25e-3;  // printed resolution of level 0 (~100 dpi... 0.25 mm)

// A printed marker texture: `cells` black/white cells at k texels each, plus a
// one-cell paper rim so the marker's outer edge is interior to the texture.
PlaneTexture marker_texture(const MarkerLayout& layout, int id, double length_m, const Eigen::Vector3d& top_left,
                            const Eigen::Vector3d& axis_u, const Eigen::Vector3d& axis_v) {
  const int cells = layout.dictionary->markerSize + 2;
  const int k = std::max(2, static_cast<int>(std::lround(length_m / cells / kTargetTexelM)));
  cv::Mat m;
  cv::aruco::drawMarker(layout.dictionary, id, cells * k, m, 1);
  const double texel = length_m / (cells * k);
  return make_plane_texture(printed_marker(m, k), texel, top_left - k * texel * (axis_u + axis_v), axis_u, axis_v,
                            kPaperGrey);
}

PlaneTexture blank_texture(double w_m, double h_m, const Eigen::Vector3d& top_left, int grey) {
  const double texel = 1e-3;
  cv::Mat m(static_cast<int>(std::ceil(h_m / texel)), static_cast<int>(std::ceil(w_m / texel)), CV_8UC1,
            cv::Scalar(grey));
  return make_plane_texture(m, texel, top_left, Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY(), grey);
}

}  // namespace

CameraCalibration synthetic_calibration(int width, int height) {
  CameraCalibration c;
  c.image_width = width;
  c.image_height = height;
  const double f = 900.0 * width / 1280.0;
  c.camera_matrix = cv::Matx33d(f, 0, 0.5 * (width - 1), 0, f, 0.5 * (height - 1), 0, 0, 1);
  c.distortion.assign(5, 0.0);
  return c;
}

SyntheticCamera::SyntheticCamera(CameraCalibration calib, MarkerLayout layout, SyntheticScript script,
                                 SyntheticOptions options)
    : calib_(std::move(calib)), layout_(std::move(layout)), script_(std::move(script)), options_(options) {
  const int s = std::max(1, options_.supersample);
  options_.supersample = s;
  // A low-resolution pixel u covers supersampled pixels s*u .. s*u+s-1, whose
  // centres average to u: u_hi = s*u + (s-1)/2.
  K_hi_ << s * calib_.fx(), 0, s * calib_.cx() + 0.5 * (s - 1), 0, s * calib_.fy(), s * calib_.cy() + 0.5 * (s - 1),
      0, 0, 1;
  bool distorted = false;
  for (double d : calib_.distortion) distorted = distorted || d != 0.0;
  if (distorted) {
    // For every output (distorted) pixel, where it lies in the ideal image.
    std::vector<cv::Point2f> px;
    px.reserve(static_cast<size_t>(calib_.image_width) * calib_.image_height);
    for (int y = 0; y < calib_.image_height; ++y)
      for (int x = 0; x < calib_.image_width; ++x) px.emplace_back(static_cast<float>(x), static_cast<float>(y));
    std::vector<cv::Point2f> ideal;
    cv::undistortPoints(px, ideal, calib_.camera_matrix, calib_.distortion, cv::noArray(), calib_.camera_matrix);
    distort_map_x_.create(calib_.image_height, calib_.image_width, CV_32F);
    distort_map_y_.create(calib_.image_height, calib_.image_width, CV_32F);
    for (int i = 0; i < static_cast<int>(ideal.size()); ++i) {
      distort_map_x_.at<float>(i / calib_.image_width, i % calib_.image_width) = ideal[i].x;
      distort_map_y_.at<float>(i / calib_.image_width, i % calib_.image_width) = ideal[i].y;
    }
  }

  const WorldBoardLayout& b = layout_.world_board;
  paper_ = blank_texture(b.width() + 2 * kPaperMarginM, b.height() + 2 * kPaperMarginM,
                         {-0.5 * b.width() - kPaperMarginM, 0.5 * b.height() + kPaperMarginM, 0}, kPaperGrey);
  for (int i = 0; i < b.marker_count(); ++i) {
    const cv::Point3f tl = layout_.world_corners(i)[0];
    board_markers_.push_back(marker_texture(layout_, b.first_id + i, b.marker_length, {tl.x, tl.y, tl.z},
                                            Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()));
  }
  const double L = layout_.tool.marker_length;
  card_ = blank_texture(L + 2 * kCardMarginM, L + 2 * kCardMarginM, {-0.5 * L - kCardMarginM, 0.5 * L + kCardMarginM, 0},
                        kPaperGrey);
  tool_marker_ = marker_texture(layout_, layout_.tool.id, L, {-0.5 * L, 0.5 * L, 0}, Eigen::Vector3d::UnitX(),
                                -Eigen::Vector3d::UnitY());
}


// Sub-exposure instant k of n about t: evenly spaced over [t - e/2, t + e/2].
static double sub_instant(double t, double e, int k, int n) { return t + e * ((k + 0.5) / n - 0.5); }

std::vector<ConvexPiece> SyntheticCamera::hand(double thumb_reach) const {
  const double L = layout_.tool.marker_length;
  return hand_pieces(L, 0.5 * L + kCardMarginM, thumb_reach);
}

std::vector<Eigen::Vector3d> SyntheticCamera::tool_points(double thumb_reach) const {
  const double c = 0.5 * layout_.tool.marker_length + kCardMarginM;
  std::vector<Eigen::Vector3d> pts = {{-c, -c, 0}, {c, -c, 0}, {c, c, 0}, {-c, c, 0}};
  if (script_.hand)
    for (const ConvexPiece& piece : hand(thumb_reach)) pts.insert(pts.end(), piece.begin(), piece.end());
  return pts;
}

std::pair<int, int> SyntheticCamera::sub_exposures(double t) const {
  const double e = options_.exposure_s;
  if (e <= 0) return {1, 1};
  const Eigen::Matrix3d& K = K_hi_;
  const double to_px = 1.0 / options_.supersample;
  const Pose cam0 = script_.T_world_camera(t - 0.5 * e).inverse(), cam1 = script_.T_world_camera(t + 0.5 * e).inverse();
  auto steps = [&](double px) {
    return std::clamp(static_cast<int>(std::ceil(px / options_.blur_step_px)), 1, std::max(1, options_.max_sub_exposures));
  };
  auto motion = [&](const Pose& a, const Pose& b, const std::vector<Eigen::Vector3d>& pts) {
    double m = 0;
    for (const Eigen::Vector3d& x : pts) {
      const Eigen::Vector3d pa = a * x, pb = b * x;
      if (pa.z() <= 0.01 || pb.z() <= 0.01) continue;
      m = std::max(m, ((K * pa).hnormalized() - (K * pb).hnormalized()).norm() * to_px);
    }
    return m;
  };
  const WorldBoardLayout& b = layout_.world_board;
  const double hw = 0.5 * b.width(), hh = 0.5 * b.height();
  const int n_board = steps(motion(cam0, cam1, {{-hw, -hh, 0}, {hw, -hh, 0}, {hw, hh, 0}, {-hw, hh, 0}}));
  int n_tool = 1;
  if (script_.tool_visible(t))
    n_tool = steps(motion(cam0 * script_.T_world_tool(t - 0.5 * e), cam1 * script_.T_world_tool(t + 0.5 * e),
                          tool_points(script_.thumb_reach(t))));
  return {n_board, std::max(n_board, n_tool)};
}

void SyntheticCamera::draw_board(cv::Mat& hi, const Eigen::Matrix3d& K, const Pose& T_camera_world) const {
  draw_plane(hi, K, T_camera_world, paper_);
  for (const PlaneTexture& m : board_markers_) draw_plane(hi, K, T_camera_world, m);
}

void SyntheticCamera::draw_tool(cv::Mat& hi, const Eigen::Matrix3d& K, const Pose& T_camera_tool, double reach) const {
  draw_plane(hi, K, T_camera_tool, card_);
  draw_plane(hi, K, T_camera_tool, tool_marker_);
  if (script_.hand)
    draw_pieces(hi, K, T_camera_tool, hand(reach), kSkinGrey);
}

cv::Mat SyntheticCamera::downsample(const cv::Mat& hi, cv::Size size) const {
  if (options_.supersample == 1) return hi;
  cv::Mat lo;
  cv::resize(hi, lo, size, 0, 0, cv::INTER_AREA);
  return lo;
}

cv::Mat SyntheticCamera::finish(cv::Mat grey, double light_gain, std::uint64_t noise_seed) const {
  if (!distort_map_x_.empty()) {
    cv::Mat d;
    cv::remap(grey, d, distort_map_x_, distort_map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(kTableGrey));
    grey = d;
  }
  if (options_.blur_sigma > 0) cv::GaussianBlur(grey, grey, cv::Size(), options_.blur_sigma);
  if (options_.noise_sigma > 0 || light_gain != 1.0) {
    cv::Mat f;
    grey.convertTo(f, CV_32F, light_gain);
    if (options_.noise_sigma > 0) {
      cv::Mat noise(grey.size(), CV_32F);
      cv::RNG rng(options_.seed * 0x9E3779B97F4A7C15ull + noise_seed + 1);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.noise_sigma);
      f += noise;
    }
    f.convertTo(grey, CV_8U);
  }
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Mat SyntheticCamera::render_textures(const Pose& T_world_camera,
                                         const std::vector<std::pair<const PlaneTexture*, Pose>>& items,
                                         std::uint64_t noise_seed) const {
  const int s = options_.supersample;
  cv::Mat hi(calib_.image_height * s, calib_.image_width * s, CV_8UC1, cv::Scalar(kTableGrey));
  const Pose T_camera_world = T_world_camera.inverse();
  for (const auto& [texture, T_world_body] : items) draw_plane(hi, K_hi_, T_camera_world * T_world_body, *texture);
  return finish(downsample(hi, frame_size()), 1.0, noise_seed);
}

cv::Mat SyntheticCamera::render(const Pose& T_world_camera, const Pose* T_world_tool, std::uint64_t noise_seed) const {
  std::vector<std::pair<const PlaneTexture*, Pose>> items;
  items.emplace_back(&paper_, Pose::Identity());
  for (const PlaneTexture& m : board_markers_) items.emplace_back(&m, Pose::Identity());
  if (T_world_tool) {
    items.emplace_back(&card_, *T_world_tool);
    items.emplace_back(&tool_marker_, *T_world_tool);
  }
  return render_textures(T_world_camera, items, noise_seed);
}

void SyntheticCamera::composite_tool(cv::Mat& board, double t, double span, int n) const {
  const int s = options_.supersample;
  const Pose T_camera_world = script_.T_world_camera(t).inverse();
  // The region every sub-exposure's tool and hand fall in.
  cv::Rect roi;
  for (int k = 0; k < n; ++k) {
    const double tk = sub_instant(t, span, k, n);
    const Pose T = T_camera_world * script_.T_world_tool(tk);
    for (const Eigen::Vector3d& x : tool_points(script_.thumb_reach(tk))) {
      const Eigen::Vector3d c = T * x;
      if (c.z() <= 0.01) continue;
      const Eigen::Vector2d px = (K_hi_ * c).hnormalized() / s;
      if (!px.allFinite() || px.cwiseAbs().maxCoeff() > 1e6) continue;
      const cv::Rect r(static_cast<int>(std::floor(px.x())) - 2, static_cast<int>(std::floor(px.y())) - 2, 5, 5);
      roi = roi.empty() ? r : (roi | r);
    }
  }
  roi &= cv::Rect(cv::Point(0, 0), board.size());
  if (roi.empty()) return;
  cv::Mat under, under_hi;
  board(roi).convertTo(under, CV_8U);
  cv::resize(under, under_hi, cv::Size(roi.width * s, roi.height * s), 0, 0, cv::INTER_NEAREST);
  Eigen::Matrix3d K = K_hi_;
  K(0, 2) -= roi.x * s;
  K(1, 2) -= roi.y * s;
  cv::Mat acc(roi.size(), CV_32F, cv::Scalar(0));
  for (int k = 0; k < n; ++k) {
    const double tk = sub_instant(t, span, k, n);
    cv::Mat layer = under_hi.clone();
    // The camera moves too little within one board sub-exposure to matter for the tool's region.
    draw_tool(layer, K, T_camera_world * script_.T_world_tool(tk), script_.thumb_reach(tk));
    cv::accumulate(downsample(layer, roi.size()), acc);
  }
  cv::Mat(acc / n).copyTo(board(roi));
}

cv::Mat SyntheticCamera::render_at(double t, std::uint64_t noise_seed) const {
  const int s = options_.supersample;
  const cv::Size size = frame_size(), hi_size(size.width * s, size.height * s);
  const double e = std::max(options_.exposure_s, 0.0);
  const bool tool = script_.tool_visible(t);
  const auto [n_board, n_tool] = sub_exposures(t);
  // n_board sub-exposures of the board, each carrying its share of the tool's.
  const int per = (n_tool + n_board - 1) / n_board;
  cv::Mat sum(size, CV_32F, cv::Scalar(0));
  for (int k = 0; k < n_board; ++k) {
    const double tk = sub_instant(t, e, k, n_board);
    cv::Mat hi(hi_size, CV_8UC1, cv::Scalar(kTableGrey));
    draw_board(hi, K_hi_, script_.T_world_camera(tk).inverse());
    cv::Mat board;
    downsample(hi, size).convertTo(board, CV_32F);
    if (tool) composite_tool(board, tk, e / n_board, per);
    sum += board;
  }
  cv::Mat grey;
  sum.convertTo(grey, CV_8U, 1.0 / n_board);
  return finish(grey, script_.light_gain(t), noise_seed);
}

double SyntheticCamera::tool_visible_fraction(double t) const {
  if (!script_.tool_visible(t)) return 0.0;
  const Pose T = script_.T_world_camera(t).inverse() * script_.T_world_tool(t);
  Eigen::Matrix3d K;
  K << calib_.fx(), 0, calib_.cx(), 0, calib_.fy(), calib_.cy(), 0, 0, 1;
  std::vector<cv::Point2f> quad;
  for (const cv::Point3f& c : layout_.tool_corners()) {
    const Eigen::Vector3d p = T * Eigen::Vector3d(c.x, c.y, c.z);
    if (p.z() <= 0.01) return 0.0;
    const Eigen::Vector2d px = (K * p).hnormalized();
    quad.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
  }
  const double area = std::abs(cv::contourArea(quad));
  if (area < 1.0) return 0.0;
  const cv::Rect box = cv::boundingRect(quad) & cv::Rect(cv::Point(0, 0), frame_size());
  if (box.empty()) return 0.0;
  constexpr int kShift = 4;
  auto fill = [&](cv::Mat& mask, const std::vector<cv::Point2f>& outline, int value) {
    std::vector<cv::Point> pts;
    for (const cv::Point2f& p : outline)
      pts.emplace_back(static_cast<int>(std::lround((p.x - box.x) * (1 << kShift))),
                       static_cast<int>(std::lround((p.y - box.y) * (1 << kShift))));
    cv::fillConvexPoly(mask, pts, cv::Scalar(value), cv::LINE_8, kShift);
  };
  cv::Mat mask(box.size(), CV_8UC1, cv::Scalar(0));
  fill(mask, quad, 255);
  if (script_.hand)
    for (const auto& outline : project_pieces(K, T, hand(script_.thumb_reach(t)))) fill(mask, outline, 0);
  return std::min(1.0, cv::countNonZero(mask) / area);
}

std::optional<StampedFrame> SyntheticCamera::grab() {
  if (options_.frames >= 0 && next_id_ >= options_.frames) {
    end_reason_ = "synthetic camera: end of script after " + std::to_string(next_id_) + " frames";
    return std::nullopt;
  }
  const double t_s = static_cast<double>(next_id_) / options_.fps;
  FrameTruth truth;
  truth.T_world_camera = script_.T_world_camera(t_s);
  truth.T_world_tool = script_.T_world_tool(t_s);
  truth.tool_visible = script_.tool_visible(t_s);
  truth.tool_visible_fraction = tool_visible_fraction(t_s);
  Frame f;
  f.bgr = render_at(t_s, static_cast<std::uint64_t>(next_id_));
  f.media_ns = s_to_ns(t_s);
  f.truth = truth;
  const std::int64_t t_ns = now_ns();
  return stamp(next_id_++, t_ns, std::move(f), t_ns);
}

}  // namespace arfluid::capture
