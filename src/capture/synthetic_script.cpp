#include "capture/synthetic_script.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "runtime/errors.hpp"

namespace arfluid::capture {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double angle) { return Eigen::AngleAxisd(angle, axis).toRotationMatrix(); }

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

// 0 before `from`, 1 inside [from + ramp, to - ramp], 0 after `to`, smooth (C1) ramps between.
double window(double t, double from, double to, double ramp) {
  if (t <= from || t >= to) return 0.0;
  const double r = std::max(ramp, 1e-9);
  const double x = std::clamp(std::min(t - from, to - t) / r, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

Pose SyntheticScript::T_world_camera(double t) const {
  const double a = kTwoPi * camera_orbit_hz * t;
  const Eigen::Vector3d eye = camera_centre + camera_orbit_radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  const Eigen::Vector3d target = camera_target + camera_pan_m * std::sin(kTwoPi * camera_pan_hz * t) * Eigen::Vector3d::UnitX();
  return look_at(eye, target);
}

Pose SyntheticScript::T_world_tool(double t) const {
  Eigen::Vector3d p = tool_centre;
  for (int i = 0; i < 3; ++i) p[i] += tool_amplitude[i] * std::sin(kTwoPi * tool_hz[i] * t + 0.7 * i);
  const double w = window(t, stir_from_s, stir_to_s, stir_ramp_s);
  const double phase = kTwoPi * stir_hz * (t - stir_from_s);
  p += w * stir_radius_m * Eigen::Vector3d(std::cos(phase) - 1.0, std::sin(phase), 0.0);
  const double twist = w * stir_twist_rad * std::sin(kTwoPi * stir_twist_hz * (t - stir_from_s));
  const Eigen::Matrix3d R = tool_base_rotation * rot(Eigen::Vector3d::UnitZ(), kTwoPi * tool_spin_hz * t + twist) *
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

double SyntheticScript::thumb_reach(double t) const { return 0.5 - 0.5 * std::cos(kTwoPi * thumb_hz * t); }

double SyntheticScript::light_gain(double t) const {
  return 1.0 - light_dim_depth * (0.5 - 0.5 * std::cos(kTwoPi * light_dim_hz * t));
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
  if (name == "stir") {
    // 0-1 s slow, 1-3 s stirring (circles of 6.5 cm at 2.6 turns/s: 1.06 m/s,
    // twisting +-63 deg at 1.1 Hz: 436 deg/s), 3-4 s nearly still, 4-5 s
    // hidden, 5-6.5 s slow again. A hand holds the tool; the camera pans; the
    // light dims by a third.
    s.camera_orbit_radius = 0.03, s.camera_orbit_hz = 0.1;
    s.camera_pan_m = 0.03, s.camera_pan_hz = 0.25;
    s.tool_amplitude = {0.01, 0.008, 0.005};
    s.tool_spin_hz = 0.05;
    s.tool_tilt_x_rad = 0.25, s.tool_tilt_x_hz = 0.1;
    s.tool_tilt_y_rad = 0.15, s.tool_tilt_y_hz = 0.07;
    s.stir_from_s = 1.0, s.stir_to_s = 3.0;
    s.stir_radius_m = 0.065, s.stir_hz = 2.6;
    s.stir_twist_rad = 1.1, s.stir_twist_hz = 1.1;
    s.tool_hidden_s = {{4.0, 5.0}};
    s.hand = true;
    s.light_dim_depth = 0.35, s.light_dim_hz = 0.3;
    return s;
  }
  if (name == "far") {
    // The camera 0.85 m from the board; the tool near the board, facing the
    // camera within ~3 degrees: ~50 px across, where the planar pose's two
    // solutions are hardest to tell apart.
    s.camera_centre = {0.0, -0.3, 0.8};
    s.camera_orbit_radius = 0.01;
    s.tool_centre = {0.03, 0.02, 0.03};
    s.tool_amplitude = {0.01, 0.01, 0.003};
    const Eigen::Vector3d to_camera = (s.camera_centre - s.tool_centre).normalized();
    s.tool_base_rotation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), to_camera).toRotationMatrix();
    s.tool_spin_hz = 0.03;
    s.tool_tilt_x_rad = 0.05, s.tool_tilt_x_hz = 0.3;
    s.tool_tilt_y_rad = 0.04, s.tool_tilt_y_hz = 0.23;
    return s;
  }
  throw InputError(source, "unknown synthetic preset '" + name +
                               "' (expected default, still, fast, hidden, stir, far or charuco)");
}

}  // namespace arfluid::capture
