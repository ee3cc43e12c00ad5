#include "capture/synthetic_camera.hpp"

#include <cmath>
#include <numbers>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "runtime/errors.hpp"
#include "runtime/time.hpp"

namespace arfluid::capture {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kTableGrey = 90;
constexpr double kPaperMarginM = 0.015;   // paper around the board's marker area
constexpr double kCardMarginM = 0.012;    // card around the tool marker
constexpr double kTargetTexelM = 0.25e-3;  // printed resolution of level 0 (~100 dpi... 0.25 mm)

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double angle) { return Eigen::AngleAxisd(angle, axis).toRotationMatrix(); }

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

Pose look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z) * z;
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Pose T = Pose::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

}  // namespace

Pose SyntheticScript::T_world_camera(double t) const {
  const double a = kTwoPi * camera_orbit_hz * t;
  const Eigen::Vector3d eye = camera_centre + camera_orbit_radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  return look_at(eye, camera_target);
}

Pose SyntheticScript::T_world_tool(double t) const {
  Eigen::Vector3d p = tool_centre;
  for (int i = 0; i < 3; ++i) p[i] += tool_amplitude[i] * std::sin(kTwoPi * tool_hz[i] * t + 0.7 * i);
  const Eigen::Matrix3d R = rot(Eigen::Vector3d::UnitZ(), kTwoPi * tool_spin_hz * t) *
                            rot(Eigen::Vector3d::UnitX(), tool_tilt_x_rad * std::sin(kTwoPi * tool_tilt_x_hz * t)) *
                            rot(Eigen::Vector3d::UnitY(), tool_tilt_y_rad * std::sin(kTwoPi * tool_tilt_y_hz * t + 1.0));
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

bool SyntheticScript::tool_visible(double t) const {
  for (const auto& [from, to] : tool_hidden_s)
    if (t >= from && t < to) return false;
  return true;
}

SyntheticScript SyntheticScript::preset(const std::string& name, const std::string& source) {
  SyntheticScript s;
  if (name == "default" || name.empty()) return s;
  if (name == "hidden") {
    s.tool_hidden_s = {{2.0, 3.0}};
    return s;
  }
  if (name == "still") {
    s.camera_orbit_radius = 0;
    s.tool_amplitude.setZero();
    s.tool_spin_hz = 0;
    s.tool_tilt_x_rad = 0.25;
    s.tool_tilt_x_hz = 0;
    s.tool_tilt_y_rad = 0.15;
    s.tool_tilt_y_hz = 0;
    return s;
  }
  if (name == "fast") {
    // Peak linear speed sqrt(0.80^2 + 0.53^2 + 0.13^2) ~ 0.97 m/s when the axes
    // line up; spin 331 deg/s plus the tilt rates peak just under 360 deg/s.
    s.tool_amplitude = {0.085, 0.0675, 0.02};
    s.tool_hz = {1.5, 1.25, 1.0};
    s.tool_spin_hz = 0.92;
    s.tool_tilt_x_rad = 0.3, s.tool_tilt_x_hz = 0.9;
    s.tool_tilt_y_rad = 0.2, s.tool_tilt_y_hz = 0.6;
    return s;
  }
  throw InputError(source, "unknown synthetic preset '" + name + "' (expected default, still, fast, hidden or charuco)");
}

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

cv::Mat SyntheticCamera::render_textures(const Pose& T_world_camera,
                                         const std::vector<std::pair<const PlaneTexture*, Pose>>& items,
                                         std::uint64_t noise_seed) const {
  const int s = options_.supersample;
  cv::Mat hi(calib_.image_height * s, calib_.image_width * s, CV_8UC1, cv::Scalar(kTableGrey));
  const Pose T_camera_world = T_world_camera.inverse();
  for (const auto& [texture, T_world_body] : items) draw_plane(hi, K_hi_, T_camera_world * T_world_body, *texture);
  cv::Mat grey;
  if (s > 1)
    cv::resize(hi, grey, cv::Size(calib_.image_width, calib_.image_height), 0, 0, cv::INTER_AREA);
  else
    grey = hi;
  if (!distort_map_x_.empty()) {
    cv::Mat d;
    cv::remap(grey, d, distort_map_x_, distort_map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(kTableGrey));
    grey = d;
  }
  if (options_.blur_sigma > 0) cv::GaussianBlur(grey, grey, cv::Size(), options_.blur_sigma);
  if (options_.noise_sigma > 0) {
    cv::Mat noise(grey.size(), CV_32F);
    cv::RNG rng(options_.seed * 0x9E3779B97F4A7C15ull + noise_seed + 1);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.noise_sigma);
    cv::Mat f;
    grey.convertTo(f, CV_32F);
    f += noise;
    f.convertTo(grey, CV_8U);
  }
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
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
  Frame f;
  f.bgr = render(truth.T_world_camera, truth.tool_visible ? &truth.T_world_tool : nullptr,
                 static_cast<std::uint64_t>(next_id_));
  f.media_ns = s_to_ns(t_s);
  f.truth = truth;
  const std::int64_t t_ns = now_ns();
  return stamp(next_id_++, t_ns, std::move(f), t_ns);
}

}  // namespace arfluid::capture
