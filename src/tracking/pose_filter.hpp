// Kalman filter of one rigid body's pose (Eigen only, no OpenCV, so the
// simulation stage can use it without the tracking stage's dependencies).
//
// Model: constant velocity in position and orientation, driven by white-noise
// linear and angular acceleration. Nominal state p, v (world), q (Hamilton,
// T_world_body rotation), w (angular velocity, world). The covariance lives on
// the 12-dimensional error state [dp, dv, dtheta, dw] with a multiplicative
// (error-state) orientation: q = Exp(dtheta) * q_hat, dtheta in the world
// frame, so the filter never adds quaternions and stays on the unit sphere.
//
// Measurements are full poses with a 6x6 covariance over [dp, dtheta] (from
// the corners' reprojection error, see marker_detector.hpp). Each is gated by
// its Mahalanobis distance against the prediction (chi-square, 6 dof): a flip
// or an outlier is rejected. The process noise adapts to the motion (Bar-Shalom,
// Li & Kirubarajan 2001, sec. 11.2, continuous noise level adjustment): its
// level moves in log space by the log of NIS/dof after every update, so a still
// marker is smoothed hard and a moving one is followed closely; a rejected
// measurement is tried as the start of a manoeuvre: the level goes to its
// maximum and the measurement is gated again: a manoeuvre passes (and keeps
// the level), a flip or an outlier does not (and leaves it as it was). The
// level rises at once and falls by at most `max_level_drop` per update, so a
// moving marker is never smoothed as a still one.
// After `max_rejections` rejections in a row the filter restarts on the newest
// measurement (the body really is where the camera says).
//
// Lost-track policy: past `coast_after_s` without a measurement the velocity
// decays with time constant `velocity_decay_tau_s`; extrapolation stops at
// `max_prediction_s` past the last measurement; after `lost_timeout_s` the
// track is lost and the next measurement starts a new one.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "runtime/pose.hpp"
#include "runtime/time.hpp"

namespace arfluid::tracking {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

enum class TrackState {
  None,      // never measured, or reset
  Tracking,  // measured within coast_after_s
  Coasting,  // predicting without measurements, still reported
  Lost,      // no measurement for lost_timeout_s: nothing reported
};

const char* to_string(TrackState s);

struct PoseFilterParams {
  // White-noise acceleration spectral densities at the lowest and highest
  // noise level: m^2/s^3 (linear) and rad^2/s^3 (angular).
  double accel_psd_min = 1e-8, accel_psd_max = 50.0;
  double angular_psd_min = 1e-7, angular_psd_max = 500.0;
  double adapt_gain = 1.0;       // level step per unit of log(NIS / dof)
  double max_level_drop = 0.05;  // per update: calm down over ~20 frames, react at once
  double initial_level = 1.0;    // 0 = lowest noise, 1 = highest (a new track knows nothing of the motion)
  double gate_chi2 = 22.46;      // chi-square 6 dof, p = 0.999
  int max_rejections = 3;
  double initial_speed_sigma = 1.0;           // m/s, of a new track
  double initial_angular_speed_sigma = 6.0;   // rad/s
  double coast_after_s = 0.05;
  double velocity_decay_tau_s = 0.1;
  double max_prediction_s = 0.2;
  double lost_timeout_s = 0.5;
};

struct PosePrediction {
  TrackState state = TrackState::None;
  Pose pose = Pose::Identity();        // T_world_body at the asked time (valid when Tracking or Coasting)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s, world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, world
  std::int64_t age_ns = 0;  // since the last accepted measurement
  bool has_pose() const { return state == TrackState::Tracking || state == TrackState::Coasting; }
};

enum class UpdateResult { Initialized, Accepted, Rejected, Reinitialized };

class PoseFilter {
 public:
  using Matrix12d = Eigen::Matrix<double, 12, 12>;

  explicit PoseFilter(const PoseFilterParams& params = {}) : params_(params) {}

  // Folds in a measured T_world_body at t_ns with covariance R over
  // [dp (m, world), dtheta (rad, world)]. Measurements must come in time order.
  UpdateResult update(std::int64_t t_ns, const Pose& measured, const Matrix6d& R) noexcept {
    if (!has_track_ || t_ns - x_.t_ns > s_to_ns(params_.lost_timeout_s)) {
      initialize(t_ns, measured, R);
      return UpdateResult::Initialized;
    }
    State pred = propagate(x_, t_ns);
    const Vector6d y = innovation(pred, measured);
    Eigen::LLT<Matrix6d> llt(H_P_Ht(pred.P) + R);
    double nis = y.dot(llt.solve(y));
    const double level_before = level_;
    if (!(nis <= params_.gate_chi2) && level_ < 1.0) {
      // Outside the gate at this noise level: if a manoeuvre at the highest
      // level explains it, it is one; otherwise it is an outlier or a flip.
      level_ = 1.0;
      pred = propagate(x_, t_ns);
      llt.compute(H_P_Ht(pred.P) + R);
      nis = y.dot(llt.solve(y));
    }
    last_nis_ = nis;
    if (!(nis <= params_.gate_chi2)) {
      level_ = level_before;
      if (++rejections_ >= params_.max_rejections) {
        initialize(t_ns, measured, R);
        return UpdateResult::Reinitialized;
      }
      return UpdateResult::Rejected;
    }
    rejections_ = 0;
    // K = P H^T S^-1 with H selecting [dp, dtheta] (error-state rows 0-2, 6-8).
    Eigen::Matrix<double, 12, 6> PHt;
    PHt.leftCols<3>() = pred.P.template middleCols<3>(0);
    PHt.rightCols<3>() = pred.P.template middleCols<3>(6);
    const Eigen::Matrix<double, 12, 6> K = llt.solve(PHt.transpose()).transpose();
    const Eigen::Matrix<double, 12, 1> dx = K * y;
    pred.p += dx.segment<3>(0);
    pred.v += dx.segment<3>(3);
    pred.q = (exp_map(dx.segment<3>(6)) * pred.q).normalized();
    pred.w += dx.segment<3>(9);
    // P = (I - K H) P, with H selecting rows [0-2, 6-8]: K times those rows of P.
    Eigen::Matrix<double, 6, 12> HP;
    HP.topRows<3>() = pred.P.template middleRows<3>(0);
    HP.bottomRows<3>() = pred.P.template middleRows<3>(6);
    pred.P.noalias() -= K * HP;
    pred.P = 0.5 * (pred.P + pred.P.transpose()).eval();
    x_ = pred;
    const double step = params_.adapt_gain * std::log(std::clamp(nis / 6.0, 1e-4, 1e4)) / std::log(level_span());
    level_ = std::clamp(level_ + std::max(step, -params_.max_level_drop), 0.0, 1.0);
    return UpdateResult::Accepted;
  }

  // Squared Mahalanobis distance of a measurement from the prediction at t_ns;
  // +infinity without a track. Leaves the filter unchanged.
  double mahalanobis2(std::int64_t t_ns, const Pose& measured, const Matrix6d& R) const noexcept {
    if (!has_track_ || t_ns - x_.t_ns > s_to_ns(params_.lost_timeout_s)) return std::numeric_limits<double>::infinity();
    const State pred = propagate(x_, t_ns);
    const Vector6d y = innovation(pred, measured);
    return y.dot((H_P_Ht(pred.P) + R).llt().solve(y));
  }

  // The body's pose at t_ns under the lost-track policy.
  PosePrediction predict(std::int64_t t_ns) const noexcept {
    PosePrediction out;
    if (!has_track_) return out;
    out.age_ns = t_ns - x_.t_ns;
    if (out.age_ns > s_to_ns(params_.lost_timeout_s)) {
      out.state = TrackState::Lost;
      return out;
    }
    out.state = out.age_ns > s_to_ns(params_.coast_after_s) ? TrackState::Coasting : TrackState::Tracking;
    const State s = propagate_mean(x_, t_ns);
    out.pose = make_pose(s.p, s.q);
    out.velocity = s.v;
    out.angular_velocity = s.w;
    return out;
  }

  void reset() noexcept { has_track_ = false; }
  bool has_track() const noexcept { return has_track_; }
  double noise_level() const noexcept { return level_; }  // 0..1
  double last_nis() const noexcept { return last_nis_; }
  std::int64_t last_update_ns() const noexcept { return x_.t_ns; }
  const PoseFilterParams& params() const noexcept { return params_; }
  // The farthest the mean is ever extrapolated past the last measurement, s of motion at the last velocity.
  double max_extrapolation_s() const noexcept { return motion_time(1e9); }

 private:
  struct State {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    Matrix12d P = Matrix12d::Identity();
    std::int64_t t_ns = 0;
  };

  static Eigen::Quaterniond exp_map(const Eigen::Vector3d& r) noexcept {
    const double a = r.norm();
    if (a < 1e-12) return Eigen::Quaterniond::Identity();
    return Eigen::Quaterniond(Eigen::AngleAxisd(a, r / a));
  }
  static Eigen::Vector3d log_map(Eigen::Quaterniond q) noexcept {
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const double n = q.vec().norm();
    if (n < 1e-12) return 2.0 * q.vec();
    return (2.0 * std::atan2(n, q.w()) / n) * q.vec();
  }

  double level_span() const noexcept { return params_.accel_psd_max / params_.accel_psd_min; }

  // Seconds of motion at the last velocity that `dt_s` of prediction amounts
  // to: dt itself while fresh, then a decaying velocity, capped in time.
  double motion_time(double dt_s) const noexcept {
    const double g = params_.coast_after_s, tau = params_.velocity_decay_tau_s;
    const double d = std::min(std::max(dt_s, 0.0), params_.max_prediction_s);
    return d <= g ? d : g + tau * (1.0 - std::exp(-(d - g) / tau));
  }
  double velocity_factor(double dt_s) const noexcept {
    const double d = std::min(std::max(dt_s, 0.0), params_.max_prediction_s);
    return d <= params_.coast_after_s ? 1.0 : std::exp(-(d - params_.coast_after_s) / params_.velocity_decay_tau_s);
  }

  State propagate_mean(const State& x, std::int64_t t_ns) const noexcept {
    const double dt = ns_to_s(t_ns - x.t_ns);
    const double m = motion_time(dt), f = velocity_factor(dt);
    State s = x;
    s.p = x.p + m * x.v;
    s.q = (exp_map(m * x.w) * x.q).normalized();
    s.v = f * x.v;
    s.w = f * x.w;
    s.t_ns = t_ns;
    return s;
  }

  State propagate(const State& x, std::int64_t t_ns) const noexcept {
    State s = propagate_mean(x, t_ns);
    const double dt = std::max(ns_to_s(t_ns - x.t_ns), 0.0);
    const double m = motion_time(dt), f = velocity_factor(dt);
    Matrix12d F = Matrix12d::Identity();
    F.block<3, 3>(0, 3) = m * Eigen::Matrix3d::Identity();
    F.block<3, 3>(3, 3) = f * Eigen::Matrix3d::Identity();
    F.block<3, 3>(6, 9) = m * Eigen::Matrix3d::Identity();
    F.block<3, 3>(9, 9) = f * Eigen::Matrix3d::Identity();
    const double qa = params_.accel_psd_min * std::pow(level_span(), level_);
    const double qw = params_.angular_psd_min *
                      std::pow(params_.angular_psd_max / params_.angular_psd_min, level_);
    Matrix12d Q = Matrix12d::Zero();
    const double dt2 = dt * dt, dt3 = dt2 * dt;
    for (int b : {0, 6}) {
      const double q = b == 0 ? qa : qw;
      Q.block<3, 3>(b, b) = (q * dt3 / 3.0) * Eigen::Matrix3d::Identity();
      Q.block<3, 3>(b, b + 3) = Q.block<3, 3>(b + 3, b) = (q * dt2 / 2.0) * Eigen::Matrix3d::Identity();
      Q.block<3, 3>(b + 3, b + 3) = (q * dt) * Eigen::Matrix3d::Identity();
    }
    s.P = F * x.P * F.transpose() + Q;
    return s;
  }

  static Matrix6d H_P_Ht(const Matrix12d& P) noexcept {
    Matrix6d S;
    S.block<3, 3>(0, 0) = P.block<3, 3>(0, 0);
    S.block<3, 3>(0, 3) = P.block<3, 3>(0, 6);
    S.block<3, 3>(3, 0) = P.block<3, 3>(6, 0);
    S.block<3, 3>(3, 3) = P.block<3, 3>(6, 6);
    return S;
  }

  static Vector6d innovation(const State& pred, const Pose& measured) noexcept {
    Vector6d y;
    y.head<3>() = measured.translation() - pred.p;
    y.tail<3>() = log_map(Eigen::Quaterniond(measured.linear()).normalized() * pred.q.conjugate());
    return y;
  }

  void initialize(std::int64_t t_ns, const Pose& measured, const Matrix6d& R) noexcept {
    x_ = State{};
    x_.p = measured.translation();
    x_.q = Eigen::Quaterniond(measured.linear()).normalized();
    x_.t_ns = t_ns;
    x_.P.setZero();
    x_.P.block<3, 3>(0, 0) = R.block<3, 3>(0, 0);
    x_.P.block<3, 3>(6, 6) = R.block<3, 3>(3, 3);
    x_.P.block<3, 3>(0, 6) = R.block<3, 3>(0, 3);
    x_.P.block<3, 3>(6, 0) = R.block<3, 3>(3, 0);
    x_.P.block<3, 3>(3, 3) = std::pow(params_.initial_speed_sigma, 2) * Eigen::Matrix3d::Identity();
    x_.P.block<3, 3>(9, 9) = std::pow(params_.initial_angular_speed_sigma, 2) * Eigen::Matrix3d::Identity();
    has_track_ = true;
    level_ = params_.initial_level;
    rejections_ = 0;
  }

  PoseFilterParams params_;
  State x_;
  bool has_track_ = false;
  double level_ = 1.0;
  double last_nis_ = 0.0;
  int rejections_ = 0;
};

inline const char* to_string(TrackState s) {
  switch (s) {
    case TrackState::None: return "none";
    case TrackState::Tracking: return "tracking";
    case TrackState::Coasting: return "coasting";
    case TrackState::Lost: return "lost";
  }
  return "?";
}

}  // namespace arfluid::tracking
