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
// level moves in log space by the log of NIS/dof after every update (of a
// running mean of NIS where `nis_mean_weight` < 1: one NIS of 6 dof is
// noisy, and a level that follows it alone hunts, lagging a slow body), so a still
// marker is smoothed hard and a moving one is followed closely; a rejected
// measurement is tried as the start of a manoeuvre: the level goes to its
// maximum and the measurement is gated again: a manoeuvre passes (and keeps
// the level), a flip or an outlier does not (and leaves it as it was). The
// level rises at once and falls by at most `max_level_drop` per update, so a
// moving marker is never smoothed as a still one.
// After `max_rejections` rejections in a row the filter restarts on the newest
// measurement (the body really is where the camera says).
//
// The measurement covariance as the filter uses it (`effective_R`): the
// detector's R comes from a few residual degrees of freedom and can overstate
// the jitter several times (the tool marker's: 3-10x). Then the NIS stays
// small while the filter lags, and the adaptation above smooths a slowly
// moving body as a still one. With `noise_scale_weight` > 0 the filter learns
// R's scale from the measurements themselves: the second difference of three
// measurements close in time, c0 p0 + c1 p1 + c2 p2 with c = (1/dt1,
// -(1/dt1 + 1/dt2), 1/dt2), has covariance (c0^2 + c1^2 + c2^2) R_p under
// white noise, while a body's acceleration adds little over two frames. A
// running mean of d^T R_p^-1 d / (3 sum c^2) gives the scale (a mean of the
// ratio itself: one of its logarithm would be biased low, by 0.69x for
// chi-square 3 and more for an elongated R, and then a still body's NIS
// stays high), clamped to [noise_scale_min, 1] (never above the detector's
// R: a fast body's acceleration must not inflate it). With `decouple_measurement` the filter
// keeps only R's translation and rotation blocks: on a small, nearly
// fronto-parallel marker the translation-rotation correlation the detector
// reports is not the one its errors have, and through it a smoothed
// orientation pulled the position twice as far off along the line of sight
// as the raw measurements (`arfluid bench track`'s far script).
//
// With `imm` (the tool's filter) the process noise is not one adapted level
// but an interacting multiple model (Blom & Bar-Shalom 1988; Bar-Shalom, Li &
// Kirubarajan 2001, sec. 11.6.6): `imm_models` models at fixed levels
// `imm_levels` (model 0 optionally a still body: constant pose, a random walk
// of `imm_still_psd`), a Markov transition matrix (`imm_switch` to the faster
// models, `imm_switch_down` to the slower), each model started from the
// mixture of all (mixed in the error-state tangent space around its own
// state: orientations as Log(q_i q_j*), never added), updated, weighted by its
// likelihood N(y; 0, S); the output is the mixture. A measurement that no
// model admits is rejected (the fastest model is the manoeuvre test). The
// learned R scale, the decoupled R and the lost-track policy are shared.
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
  double adapt_gain = 1.0;       // level step per unit of log(mean NIS / dof)
  double nis_mean_weight = 1.0;  // of the newest NIS in the running mean the level follows (1: the last alone)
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
  // The measurement covariance as used (see above): 0 = the detector's R.
  double noise_scale_weight = 0.0;   // per measurement, in log space
  double noise_scale_min = 0.05;
  double noise_scale_max_gap_s = 0.1;  // three measurements within this of each other
  bool decouple_measurement = false;
  // Interacting multiple models (see the header comment): in place of the one
  // adapted level, `imm_models` models at fixed levels (constant velocity;
  // model 0 a still body where imm_still_psd >= 0), mixed every update.
  bool imm = false;
  int imm_models = 3;
  static constexpr int kMaxModels = 5;
  double imm_levels[kMaxModels] = {0.0, 0.87, 1.0, 1.0, 1.0};  // of the range above, slowest first
  double imm_switch = 0.02;        // per update, of moving to a faster model (shared among them)
  double imm_switch_down = -1;     // of moving to a slower one (negative: imm_switch)
  int imm_warmup_updates = 0;      // of a new track, over which the likelihoods' weight ramps up from 0
  // Model 0 as a still body (constant pose: velocities zero, the pose a random
  // walk of these densities, m^2/s and rad^2/s) instead of a constant velocity;
  // negative: a constant-velocity model at imm_levels[0] like the others.
  double imm_still_psd = -1, imm_still_angular_psd = -1;
};

struct PosePrediction {
  TrackState state = TrackState::None;
  Pose pose = Pose::Identity();        // T_world_body at the asked time (valid when Tracking or Coasting)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s, world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, world
  std::int64_t age_ns = 0;  // since the last accepted measurement
  bool has_pose() const { return state == TrackState::Tracking || state == TrackState::Coasting; }
};

// The hand-held tool's filter. It predicts at most 0.1 s past its last
// measurement: a stirred tool turns at up to ~17 m/s^2, and a longer guess
// strays by centimetres. Its R is decoupled and its scale learned: the tool
// marker's R overstates its jitter 3-10x, and its translation-rotation
// correlation is not the errors'. Its process noise is an IMM of four models
// (see the header comment): a still tool (constant pose, 1e-9 m^2/s and
// 1e-6 rad^2/s), and constant velocities at levels 0.75, 0.85 and 1 of
// 1e-14..50 m^2/s^3 (about 6e-3, 0.2 and 50 m^2/s^3): the one adapted
// level of before hunted on a slow circle (worst second 1.2 of raw against
// 0.87 at the best fixed level, 0.7; the IMM: 0.92; its lowest moving level
// at 0.7 gave 0.87 there, but the far script 1.050 instead of 1.038). A
// faster model is reached with probability 0.1 per update, a slower one with
// 0.002 (react at once, calm down slowly), and a new track's likelihoods ramp
// in over 10 updates (its velocity is a guess from a few measurements).
// Profiled in profiling/tracking.md (2026-12-24, session 13).
inline PoseFilterParams tool_filter_params() {
  PoseFilterParams p;
  p.max_prediction_s = 0.1;
  p.nis_mean_weight = 0.1;
  p.decouple_measurement = true;
  p.noise_scale_weight = 0.05;
  p.accel_psd_min = 1e-14;
  p.imm = true;
  p.imm_models = 4;
  p.imm_levels[0] = 0.0, p.imm_levels[1] = 0.75, p.imm_levels[2] = 0.85, p.imm_levels[3] = 1.0;
  p.imm_still_psd = 1e-9;
  p.imm_still_angular_psd = 1e-6;
  p.imm_switch = 0.1;
  p.imm_switch_down = 0.002;
  p.imm_warmup_updates = 10;
  return p;
}

enum class UpdateResult { Initialized, Accepted, Rejected, Reinitialized };

class PoseFilter {
 public:
  using Matrix12d = Eigen::Matrix<double, 12, 12>;

  explicit PoseFilter(const PoseFilterParams& params = {}) : params_(params) {}

  // Folds in a measured T_world_body at t_ns with covariance R over
  // [dp (m, world), dtheta (rad, world)]. Measurements must come in time order.
  UpdateResult update(std::int64_t t_ns, const Pose& measured, const Matrix6d& R) noexcept {
    if (params_.imm) return update_imm(t_ns, measured, R);
    if (!has_track_ || t_ns - x_.t_ns > s_to_ns(params_.lost_timeout_s)) {
      learn_noise_scale(t_ns, measured.translation(), R);
      initialize(t_ns, measured, effective_R(R));
      return UpdateResult::Initialized;
    }
    learn_noise_scale(t_ns, measured.translation(), R);
    const Matrix6d Re = effective_R(R);
    State pred = propagate(x_, t_ns);
    const Vector6d y = innovation(pred, measured);
    Eigen::LLT<Matrix6d> llt(H_P_Ht(pred.P) + Re);
    double nis = y.dot(llt.solve(y));
    const double level_before = level_;
    if (!(nis <= params_.gate_chi2) && level_ < 1.0) {
      // Outside the gate at this noise level: if a manoeuvre at the highest
      // level explains it, it is one; otherwise it is an outlier or a flip.
      level_ = 1.0;
      pred = propagate(x_, t_ns);
      llt.compute(H_P_Ht(pred.P) + Re);
      nis = y.dot(llt.solve(y));
    }
    last_nis_ = nis;
    if (!(nis <= params_.gate_chi2)) {
      level_ = level_before;
      return reject(t_ns, measured, Re);
    }
    rejections_ = 0;
    correct(pred, llt, y);
    x_ = pred;
    nis_mean_ = (1 - params_.nis_mean_weight) * nis_mean_ + params_.nis_mean_weight * nis;
    const double step = params_.adapt_gain * std::log(std::clamp(nis_mean_ / 6.0, 1e-4, 1e4)) / std::log(level_span());
    level_ = std::clamp(level_ + std::max(step, -params_.max_level_drop), 0.0, 1.0);
    return UpdateResult::Accepted;
  }

  // Squared Mahalanobis distance of a measurement from the prediction at t_ns;
  // +infinity without a track. Leaves the filter unchanged.
  double mahalanobis2(std::int64_t t_ns, const Pose& measured, const Matrix6d& R) const noexcept {
    if (!has_track_ || t_ns - x_.t_ns > s_to_ns(params_.lost_timeout_s)) return std::numeric_limits<double>::infinity();
    const State pred = params_.imm ? imm_prediction(t_ns) : propagate(x_, t_ns);
    const Vector6d y = innovation(pred, measured);
    return y.dot((H_P_Ht(pred.P) + effective_R(R)).llt().solve(y));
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
  double noise_level() const noexcept {  // 0..1; with imm the models' levels weighted by their probabilities
    if (!params_.imm) return level_;
    double l = 0;
    for (int j = 0; j < nm(); ++j) l += mu_[j] * params_.imm_levels[j];
    return l;
  }
  // With imm: model j's probability after the last update (0: the still model).
  double model_probability(int j) const noexcept { return params_.imm && j >= 0 && j < nm() ? mu_[j] : 0.0; }
  double last_nis() const noexcept { return last_nis_; }
  double noise_scale() const noexcept { return noise_scale_; }  // of the detector's R, learned (1 when off)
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

  // The measurement update of state `s`: K = P H^T S^-1 with H selecting
  // [dp, dtheta] (error-state rows 0-2, 6-8), S factored in `llt`; the error
  // injected; P = (I - K H) P, K times those rows of P, symmetrised.
  static void correct(State& s, const Eigen::LLT<Matrix6d>& llt, const Vector6d& y) noexcept {
    Eigen::Matrix<double, 12, 6> PHt;
    PHt.leftCols<3>() = s.P.template middleCols<3>(0);
    PHt.rightCols<3>() = s.P.template middleCols<3>(6);
    const Eigen::Matrix<double, 12, 6> K = llt.solve(PHt.transpose()).transpose();
    const Eigen::Matrix<double, 12, 1> dx = K * y;
    s.p += dx.segment<3>(0);
    s.v += dx.segment<3>(3);
    s.q = (exp_map(dx.segment<3>(6)) * s.q).normalized();
    s.w += dx.segment<3>(9);
    Eigen::Matrix<double, 6, 12> HP;
    HP.topRows<3>() = s.P.template middleRows<3>(0);
    HP.bottomRows<3>() = s.P.template middleRows<3>(6);
    s.P.noalias() -= K * HP;
    s.P = 0.5 * (s.P + s.P.transpose()).eval();
  }

  // A measurement outside the gate: rejected, or after max_rejections in a
  // row the start of a new track (the body really is where the camera says).
  UpdateResult reject(std::int64_t t_ns, const Pose& measured, const Matrix6d& Re) noexcept {
    if (++rejections_ < params_.max_rejections) return UpdateResult::Rejected;
    initialize(t_ns, measured, Re);
    return UpdateResult::Reinitialized;
  }

  // R as the filter uses it: decoupled and scaled (see the header comment).
  Matrix6d effective_R(const Matrix6d& R) const noexcept {
    Matrix6d out = R;
    if (params_.decouple_measurement) out.topRightCorner<3, 3>().setZero(), out.bottomLeftCorner<3, 3>().setZero();
    return noise_scale_ * out;
  }

  // Folds this measurement's position into the learned scale of R (see above).
  // Every measurement counts, the rejected ones too: the scale is the
  // detector's, not the track's.
  void learn_noise_scale(std::int64_t t_ns, const Eigen::Vector3d& p, const Matrix6d& R) noexcept {
    if (params_.noise_scale_weight <= 0) return;
    if (recent_count_ > 0 && !(t_ns > recent_t_[recent_count_ - 1] &&
                               t_ns - recent_t_[recent_count_ - 1] <= s_to_ns(params_.noise_scale_max_gap_s)))
      recent_count_ = 0;
    if (recent_count_ == 3) {
      recent_t_[0] = recent_t_[1], recent_t_[1] = recent_t_[2];
      recent_p_[0] = recent_p_[1], recent_p_[1] = recent_p_[2];
      recent_count_ = 2;
    }
    recent_t_[recent_count_] = t_ns;
    recent_p_[recent_count_] = p;
    if (++recent_count_ < 3) return;
    const double i1 = 1.0 / ns_to_s(recent_t_[1] - recent_t_[0]), i2 = 1.0 / ns_to_s(recent_t_[2] - recent_t_[1]);
    const Eigen::Vector3d d = i1 * recent_p_[0] - (i1 + i2) * recent_p_[1] + i2 * recent_p_[2];
    const double c2 = i1 * i1 + (i1 + i2) * (i1 + i2) + i2 * i2;
    const double ratio = d.squaredNorm() / (c2 * R.topLeftCorner<3, 3>().trace());  // 1 on average when R is right
    if (!std::isfinite(ratio)) return;
    // The plain mean of the first samples, then the running one: the scale is
    // learned within a second of the first measurements, not over several.
    const double w = std::max(params_.noise_scale_weight, 1.0 / ++noise_scale_samples_);
    // Capped at 3 (white noise exceeds it 3 % of the time): a manoeuvre's
    // acceleration would otherwise hold the mean above 1 for seconds.
    raw_noise_scale_ = (1 - w) * raw_noise_scale_ + w * std::min(ratio, 3.0);
    noise_scale_ = std::clamp(raw_noise_scale_, params_.noise_scale_min, 1.0);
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

  State propagate(const State& x, std::int64_t t_ns) const noexcept { return propagate(x, t_ns, level_); }
  State propagate(const State& x, std::int64_t t_ns, double level) const noexcept {
    State s = propagate_mean(x, t_ns);
    const double dt = std::max(ns_to_s(t_ns - x.t_ns), 0.0);
    const double m = motion_time(dt), f = velocity_factor(dt);
    Matrix12d F = Matrix12d::Identity();
    F.block<3, 3>(0, 3) = m * Eigen::Matrix3d::Identity();
    F.block<3, 3>(3, 3) = f * Eigen::Matrix3d::Identity();
    F.block<3, 3>(6, 9) = m * Eigen::Matrix3d::Identity();
    F.block<3, 3>(9, 9) = f * Eigen::Matrix3d::Identity();
    const double qa = params_.accel_psd_min * std::pow(level_span(), level);
    const double qw = params_.angular_psd_min *
                      std::pow(params_.angular_psd_max / params_.angular_psd_min, level);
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
    nis_mean_ = 6.0;
    rejections_ = 0;
    updates_ = 0;
    double sum = 0;
    // A new track knows nothing of the motion: the fastest model.
    for (int j = 0; j < nm(); ++j) m_[j] = x_, sum += (mu_[j] = j == nm() - 1 ? 1.0 : 1e-6);
    for (int j = 0; j < nm(); ++j) mu_[j] /= sum;
  }

  // ---- Interacting multiple models (Bar-Shalom, Li & Kirubarajan 2001, sec. 11.6.6) ----
  int nm() const noexcept { return std::clamp(params_.imm_models, 1, kMaxModels); }
  double transition(int i, int j) const noexcept {  // P(model j now | model i before)
    const int n = nm();
    const double up = i < n - 1 ? params_.imm_switch : 0.0;
    const double down = i > 0 ? (params_.imm_switch_down < 0 ? params_.imm_switch : params_.imm_switch_down) : 0.0;
    if (i == j) return 1.0 - up - down;
    return j > i ? up / (n - 1 - i) : down / i;
  }
  // The weighted mean and covariance of states at one time, in the error-state
  // tangent space around states[ref] (orientation: Log(q_i q_ref*), never a sum
  // of quaternions): P = sum w_i (P_i + (dx_i - dx)(dx_i - dx)^T).
  static State mix(const State* states, const double* w, int n, int ref) noexcept {
    using Vector12d = Eigen::Matrix<double, 12, 1>;
    const State& r = states[ref];
    Vector12d d[kMaxModels], mean = Vector12d::Zero();
    for (int i = 0; i < n; ++i) {
      d[i] << states[i].p - r.p, states[i].v - r.v, log_map(states[i].q * r.q.conjugate()), states[i].w - r.w;
      mean += w[i] * d[i];
    }
    State out = r;
    out.P.setZero();
    for (int i = 0; i < n; ++i) {
      const Vector12d e = d[i] - mean;
      out.P += w[i] * (states[i].P + e * e.transpose());
    }
    out.P = 0.5 * (out.P + out.P.transpose()).eval();
    out.p += mean.segment<3>(0);
    out.v += mean.segment<3>(3);
    out.q = (exp_map(mean.segment<3>(6)) * r.q).normalized();
    out.w += mean.segment<3>(9);
    return out;
  }
  State propagate_model(const State& x, std::int64_t t_ns, int j) const noexcept {
    if (j > 0 || params_.imm_still_psd < 0) return propagate(x, t_ns, params_.imm_levels[j]);
    // Constant pose: p, q kept, v = w = 0 (exactly: their covariance too, so
    // that the update leaves them zero), Q = q dt on the pose.
    const double dt = std::max(ns_to_s(t_ns - x.t_ns), 0.0);
    State s = x;
    s.v.setZero();
    s.w.setZero();
    s.t_ns = t_ns;
    s.P.setZero();
    s.P.block<3, 3>(0, 0) = x.P.block<3, 3>(0, 0) + params_.imm_still_psd * dt * Eigen::Matrix3d::Identity();
    s.P.block<3, 3>(6, 6) = x.P.block<3, 3>(6, 6) + params_.imm_still_angular_psd * dt * Eigen::Matrix3d::Identity();
    s.P.block<3, 3>(0, 6) = x.P.block<3, 3>(0, 6);
    s.P.block<3, 3>(6, 0) = x.P.block<3, 3>(6, 0);
    return s;
  }
  int most_probable(const double* mu) const noexcept {
    int best = 0;
    for (int j = 1; j < nm(); ++j) best = mu[j] > mu[best] ? j : best;
    return best;
  }
  // The combined prediction at t_ns: each model propagated at its level, mixed
  // with the predicted model probabilities.
  State imm_prediction(std::int64_t t_ns) const noexcept {
    State pred[kMaxModels];
    double c[kMaxModels];
    predicted_probabilities(c);
    for (int j = 0; j < nm(); ++j) pred[j] = propagate_model(m_[j], t_ns, j);
    return mix(pred, c, nm(), most_probable(c));
  }
  // c_j = sum_i pi_ij mu_i: each model's probability before the measurement.
  void predicted_probabilities(double* c) const noexcept {
    for (int j = 0; j < nm(); ++j) {
      c[j] = 0;
      for (int i = 0; i < nm(); ++i) c[j] += transition(i, j) * mu_[i];
    }
  }

  UpdateResult update_imm(std::int64_t t_ns, const Pose& measured, const Matrix6d& R) noexcept {
    learn_noise_scale(t_ns, measured.translation(), R);
    if (!has_track_ || t_ns - x_.t_ns > s_to_ns(params_.lost_timeout_s)) {
      initialize(t_ns, measured, effective_R(R));
      return UpdateResult::Initialized;
    }
    const Matrix6d Re = effective_R(R);
    const int n = nm();
    // Mixing: c_j = sum_i pi_ij mu_i, mu_i|j = pi_ij mu_i / c_j.
    double c[kMaxModels];
    predicted_probabilities(c);
    State pred[kMaxModels];
    for (int j = 0; j < n; ++j) {
      double w[kMaxModels];
      for (int i = 0; i < n; ++i) w[i] = transition(i, j) * mu_[i] / c[j];
      pred[j] = propagate_model(mix(m_, w, n, j), t_ns, j);
    }
    // Each model's innovation, NIS and log-likelihood.
    double nis[kMaxModels], loglik[kMaxModels], best_nis = std::numeric_limits<double>::infinity();
    Vector6d y[kMaxModels];
    Eigen::LLT<Matrix6d> llt[kMaxModels];
    for (int j = 0; j < n; ++j) {
      y[j] = innovation(pred[j], measured);
      llt[j].compute(H_P_Ht(pred[j].P) + Re);
      nis[j] = y[j].dot(llt[j].solve(y[j]));
      const Matrix6d L = llt[j].matrixL();
      loglik[j] = -0.5 * nis[j] - L.diagonal().array().log().sum();
      if (!std::isfinite(loglik[j])) loglik[j] = -std::numeric_limits<double>::infinity();
      best_nis = std::min(best_nis, nis[j]);
    }
    // Gating: a measurement that no model explains (the fastest is the
    // manoeuvre's) is a flip or an outlier; the models stay as they were.
    if (!(best_nis <= params_.gate_chi2)) {
      last_nis_ = best_nis;
      return reject(t_ns, measured, Re);
    }
    rejections_ = 0;
    // A new track's velocity is a guess from a few measurements: its models'
    // likelihoods count for little at first (tempered, weight k / warmup).
    ++updates_;
    const double temper = params_.imm_warmup_updates > 0 ? std::min(1.0, double(updates_) / params_.imm_warmup_updates) : 1.0;
    double top = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) top = std::max(top, loglik[j] *= temper);
    double sum = 0;
    for (int j = 0; j < n; ++j) {
      correct(pred[j], llt[j], y[j]);
      m_[j] = pred[j];
      mu_[j] = c[j] * std::exp(loglik[j] - top);
      sum += mu_[j];
    }
    for (int j = 0; j < n; ++j) mu_[j] = std::max(mu_[j] / sum, 1e-12);
    // The NIS as reported: the models' NIS weighted by their predicted probabilities.
    last_nis_ = 0;
    for (int j = 0; j < n; ++j) last_nis_ += c[j] * nis[j];
    x_ = mix(m_, mu_, n, most_probable(mu_));
    return UpdateResult::Accepted;
  }

  PoseFilterParams params_;
  State x_;
  bool has_track_ = false;
  double level_ = 1.0;
  double last_nis_ = 0.0;
  int rejections_ = 0;
  // The learned scale of R and the last measurements it is learned from.
  double raw_noise_scale_ = 1.0, noise_scale_ = 1.0;
  long noise_scale_samples_ = 0;
  double nis_mean_ = 6.0;
  std::int64_t recent_t_[3] = {};
  Eigen::Vector3d recent_p_[3];
  int recent_count_ = 0;
  // With imm: each model's state and probability (x_ is their combination).
  static constexpr int kMaxModels = PoseFilterParams::kMaxModels;
  State m_[kMaxModels];
  double mu_[kMaxModels] = {1.0};
  long updates_ = 0;  // accepted since the track began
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
