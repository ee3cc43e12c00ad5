// PoseFilter on simulated measurements (no images): smoothing of a still body,
// following a fast one, a slow one under an overstated R, gating of outliers
// and flips, the lost-track policy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>
#include <random>
#include <utility>

#include "tracking/pose_filter.hpp"

using namespace arfluid;
using namespace arfluid::tracking;

namespace {

constexpr double kDt = 1.0 / 30;

Matrix6d noise_cov(double sp, double sr) {
  Matrix6d R = Matrix6d::Zero();
  R.diagonal() << sp * sp, sp * sp, sp * sp, sr * sr, sr * sr, sr * sr;
  return R;
}

Pose noisy(const Pose& T, double sp, double sr, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  const Eigen::Vector3d dp(n(rng) * sp, n(rng) * sp, n(rng) * sp), dr(n(rng) * sr, n(rng) * sr, n(rng) * sr);
  Pose out = T;
  out.translation() += dp;
  out.linear() = Eigen::AngleAxisd(dr.norm(), dr.normalized()).toRotationMatrix() * T.linear();
  return out;
}

Pose moving(double t) {
  return make_pose(Eigen::Vector3d(0.1 * std::sin(9.0 * t), 0.08 * std::cos(7.0 * t), 0.1),
                   Eigen::Quaterniond(Eigen::AngleAxisd(5.5 * t, Eigen::Vector3d::UnitZ())));
}

}  // namespace

TEST(PoseFilter, StillBodyIsSmoothed) {
  PoseFilter f;
  std::mt19937 rng(3);
  const Pose truth = make_pose(Eigen::Vector3d(0.05, -0.02, 0.1), Eigen::Quaterniond(0.9, 0.1, 0.3, 0.2));
  const double sp = 0.5e-3, sr = 0.003;
  double raw2 = 0, filt2 = 0, rot_filt2 = 0, rot_raw2 = 0;
  for (int i = 0; i < 300; ++i) {
    const std::int64_t t = s_to_ns(i * kDt);
    const Pose m = noisy(truth, sp, sr, rng);
    f.update(t, m, noise_cov(sp, sr));
    if (i < 150) continue;
    const PosePrediction p = f.predict(t);
    raw2 += (m.translation() - truth.translation()).squaredNorm();
    filt2 += (p.pose.translation() - truth.translation()).squaredNorm();
    rot_raw2 += std::pow(rotation_angle_between(m, truth), 2);
    rot_filt2 += std::pow(rotation_angle_between(p.pose, truth), 2);
  }
  EXPECT_LT(std::sqrt(filt2 / raw2), 0.25);
  EXPECT_LT(std::sqrt(rot_filt2 / rot_raw2), 0.25);
  EXPECT_LT(f.noise_level(), 0.2);
}

namespace {

// `moving` measured for 200 frames (0.5 mm, 3 mrad noise) through `f`: never
// restarted (nor, with `no_rejections`, rejected); its worst translation and
// rotation error past the first 10 frames.
std::pair<double, double> follow_moving_body(PoseFilter& f, std::mt19937& rng, bool no_rejections) {
  const double sp = 0.5e-3, sr = 0.003;
  double worst = 0, worst_rot = 0;
  for (int i = 0; i < 200; ++i) {
    const double t = i * kDt;
    const UpdateResult r = f.update(s_to_ns(t), noisy(moving(t), sp, sr, rng), noise_cov(sp, sr));
    EXPECT_NE(r, UpdateResult::Reinitialized) << "frame " << i;
    if (no_rejections) {
      EXPECT_NE(r, UpdateResult::Rejected) << "frame " << i;
    }
    if (i < 10) continue;
    const PosePrediction p = f.predict(s_to_ns(t));
    worst = std::max(worst, (p.pose.translation() - moving(t).translation()).norm());
    worst_rot = std::max(worst_rot, rotation_angle_between(p.pose, moving(t)));
  }
  return {worst, worst_rot};
}

}  // namespace

TEST(PoseFilter, FastBodyIsFollowed) {
  PoseFilter f;
  std::mt19937 rng(4);
  const auto [worst, worst_rot] = follow_moving_body(f, rng, false);
  EXPECT_LT(worst, 0.005);
  EXPECT_LT(worst_rot, 0.05);
}

// The tool's filter on a still body whose R the detector overstates
// threefold: the scale is learned (1/9 of the variance), and the body is still
// smoothed (0.31 of the raw error here; `arfluid bench track`'s still script
// meets its 0.25, with its R overstated about tenfold). A scale learned too
// low (the filter then follows each measurement) gives about 0.8.
TEST(PoseFilter, StillToolIsSmoothedUnderAnOverstatedR) {
  PoseFilter f(tool_filter_params());
  std::mt19937 rng(6);
  const Pose truth = make_pose(Eigen::Vector3d(0.05, -0.02, 0.1), Eigen::Quaterniond(0.9, 0.1, 0.3, 0.2));
  const double sp = 0.3e-3, sr = 0.002;
  double raw2 = 0, filt2 = 0;
  for (int i = 0; i < 300; ++i) {
    const std::int64_t t = s_to_ns(i * kDt);
    const Pose m = noisy(truth, sp, sr, rng);
    f.update(t, m, noise_cov(3 * sp, 3 * sr));
    if (i < 150) continue;
    raw2 += (m.translation() - truth.translation()).squaredNorm();
    filt2 += (f.predict(t).pose.translation() - truth.translation()).squaredNorm();
  }
  EXPECT_LT(std::sqrt(filt2 / raw2), 0.4);
  EXPECT_NEAR(f.noise_scale(), 1.0 / 9, 0.05);
}

// A slow circle (4 cm at 6 cm/s) measured with 0.3 mm noise under an R that
// claims 0.9 mm. The one adapted level (imm off): with the detector's R the
// NIS stays small while the filter lags, it calms to its still level and is
// 2.6 times worse than the raw measurements over its worst second; with R's
// scale learned it follows, at 1.17, but not better than raw: the level hunts
// (one fixed level, the best for this circle, gives 0.87). The tool's IMM
// (constant-velocity models at fixed levels, one of them near that best
// level) follows at 0.92, and at 0.89 even with the detector's R.
namespace {

double worst_second_slow_circle(const PoseFilterParams& params) {
  PoseFilter f(params);
  std::mt19937 rng(7);
  const double sp = 0.3e-3, sr = 0.002;
  auto circle = [](double t) {
    return make_pose(Eigen::Vector3d(0.04 * std::cos(1.5 * t), 0.04 * std::sin(1.5 * t), 0.3),
                     Eigen::Quaterniond::Identity());
  };
  std::vector<double> raw, filtered;
  for (int i = 0; i < 180; ++i) {
    const double t = i * kDt;
    const Pose m = noisy(circle(t), sp, sr, rng);
    f.update(s_to_ns(t), m, noise_cov(3 * sp, 3 * sr));
    raw.push_back((m.translation() - circle(t).translation()).norm());
    filtered.push_back((f.predict(s_to_ns(t)).pose.translation() - circle(t).translation()).norm());
  }
  double worst = 0;
  for (size_t a = 30; a + 30 <= raw.size(); ++a) {  // from the second second: past the start
    double er = 0, ef = 0;
    for (size_t i = a; i < a + 30; ++i) er += raw[i], ef += filtered[i];
    worst = std::max(worst, ef / er);
  }
  return worst;
}

}  // namespace

TEST(PoseFilter, SlowBodyUnderAnOverstatedRIsFollowed) {
  PoseFilterParams adapted = tool_filter_params();
  adapted.imm = false;
  PoseFilterParams adapted_fixed_r = adapted, imm_fixed_r = tool_filter_params();
  adapted_fixed_r.noise_scale_weight = imm_fixed_r.noise_scale_weight = 0;  // the detector's R as given
  const double with_r = worst_second_slow_circle(adapted_fixed_r), learned = worst_second_slow_circle(adapted);
  const double imm_with_r = worst_second_slow_circle(imm_fixed_r), imm = worst_second_slow_circle(tool_filter_params());
  std::printf("slow circle, worst second filtered / raw: adapted level: R as given %.2f, scale learned %.2f; "
              "IMM: R as given %.2f, scale learned %.2f\n", with_r, learned, imm_with_r, imm);
  EXPECT_GT(with_r, 1.5);  // the condition is hard enough to fail without the learned scale
  EXPECT_LT(learned, 0.6 * with_r);
  EXPECT_LT(learned, 1.3);
  EXPECT_LT(imm, 0.95);  // better than raw: the IMM does not hunt
  EXPECT_LT(imm_with_r, 1.0);
}

// The tool's IMM keeps the single-level filter's behaviour: a fast body is
// followed (a manoeuvre accepted), a flip and an outlier are rejected, a
// persistent jump restarts the track.
TEST(PoseFilter, ImmFollowsAFastBodyAndGatesFlips) {
  PoseFilter f(tool_filter_params());
  std::mt19937 rng(4);
  const double sp = 0.5e-3, sr = 0.003;
  const auto [worst, worst_rot] = follow_moving_body(f, rng, true);
  EXPECT_LT(worst, 0.005);
  EXPECT_LT(worst_rot, 0.05);
  EXPECT_GT(f.noise_level(), 0.8);  // the fast models
  // Still, then a flip, an outlier, the truth again, a persistent jump.
  PoseFilter g(tool_filter_params());
  const Pose truth = make_pose(Eigen::Vector3d(0, 0, 0.1), Eigen::Quaterniond::Identity());
  for (int i = 0; i < 60; ++i) g.update(s_to_ns(i * kDt), noisy(truth, sp, sr, rng), noise_cov(sp, sr));
  EXPECT_GT(g.model_probability(0), 0.9);  // the still model
  Pose flip = truth;
  flip.linear() = Eigen::AngleAxisd(0.87, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_EQ(g.update(s_to_ns(60 * kDt), flip, noise_cov(sp, sr)), UpdateResult::Rejected);
  Pose jump = truth;
  jump.translation().x() += 0.5;
  EXPECT_EQ(g.update(s_to_ns(61 * kDt), jump, noise_cov(sp, sr)), UpdateResult::Rejected);
  EXPECT_LT(g.predict(s_to_ns(61 * kDt)).pose.translation().x(), 0.01);
  EXPECT_EQ(g.update(s_to_ns(62 * kDt), truth, noise_cov(sp, sr)), UpdateResult::Accepted);
  UpdateResult last = UpdateResult::Accepted;
  for (int i = 0; i < g.params().max_rejections; ++i) {
    Pose far = truth;
    far.translation().x() += 2.0;
    last = g.update(s_to_ns((63 + i) * kDt), far, noise_cov(sp, sr));
  }
  EXPECT_EQ(last, UpdateResult::Reinitialized);
  EXPECT_NEAR(g.predict(s_to_ns(65 * kDt)).pose.translation().x(), 2.0, 1e-6);
}

TEST(PoseFilter, OutliersAndFlipsAreGated) {
  PoseFilter f;
  std::mt19937 rng(5);
  const double sp = 0.5e-3, sr = 0.003;
  const Pose truth = make_pose(Eigen::Vector3d(0, 0, 0.1), Eigen::Quaterniond::Identity());
  for (int i = 0; i < 60; ++i) f.update(s_to_ns(i * kDt), noisy(truth, sp, sr, rng), noise_cov(sp, sr));
  // A planar flip: the marker's normal mirrored, 50 degrees off.
  Pose flip = truth;
  flip.linear() = Eigen::AngleAxisd(0.87, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_EQ(f.update(s_to_ns(60 * kDt), flip, noise_cov(sp, sr)), UpdateResult::Rejected);
  Pose jump = truth;
  jump.translation().x() += 0.5;  // a misdetection elsewhere
  EXPECT_EQ(f.update(s_to_ns(61 * kDt), jump, noise_cov(sp, sr)), UpdateResult::Rejected);
  EXPECT_LT(f.predict(s_to_ns(61 * kDt)).pose.translation().x(), 0.01);
  EXPECT_LT(rotation_angle_between(f.predict(s_to_ns(61 * kDt)).pose, truth), 0.05);
  // The truth is accepted again; a persistent jump is believed after max_rejections.
  EXPECT_EQ(f.update(s_to_ns(62 * kDt), truth, noise_cov(sp, sr)), UpdateResult::Accepted);
  UpdateResult last = UpdateResult::Accepted;
  for (int i = 0; i < f.params().max_rejections; ++i) {
    Pose far = truth;
    far.translation().x() += 2.0;  // beyond any manoeuvre the noise model allows
    last = f.update(s_to_ns((63 + i) * kDt), far, noise_cov(sp, sr));
  }
  EXPECT_EQ(last, UpdateResult::Reinitialized);
}

TEST(PoseFilter, LostTrackPolicy) {
  PoseFilter f;
  const double sp = 0.5e-3, sr = 0.003;
  // Moving at 0.5 m/s along x until t = 1 s, then no measurements.
  for (int i = 0; i <= 30; ++i) {
    const double t = i * kDt;
    f.update(s_to_ns(t), make_pose(Eigen::Vector3d(0.5 * t, 0, 0), Eigen::Quaterniond::Identity()), noise_cov(sp, sr));
  }
  const std::int64_t t0 = s_to_ns(30 * kDt);
  const PoseFilterParams& p = f.params();
  EXPECT_EQ(f.predict(t0).state, TrackState::Tracking);
  EXPECT_EQ(f.predict(t0 + s_to_ns(p.coast_after_s + 0.01)).state, TrackState::Coasting);
  // Extrapolation: at most the decayed reach, and frozen past max_prediction_s.
  const double reach = 0.5 * f.max_extrapolation_s();
  const double x0 = f.predict(t0).pose.translation().x();
  const double at_bound = f.predict(t0 + s_to_ns(p.max_prediction_s)).pose.translation().x();
  const double later = f.predict(t0 + s_to_ns(p.lost_timeout_s - 0.01)).pose.translation().x();
  EXPECT_NEAR(at_bound - x0, reach, 0.01);
  EXPECT_LT(reach, 0.5 * p.max_prediction_s);  // the velocity decayed
  EXPECT_DOUBLE_EQ(later, at_bound);
  EXPECT_LT(f.predict(t0 + s_to_ns(p.max_prediction_s)).velocity.norm(), 0.5 * 0.5);
  EXPECT_EQ(f.predict(t0 + s_to_ns(p.lost_timeout_s + 0.01)).state, TrackState::Lost);
  EXPECT_FALSE(f.predict(t0 + s_to_ns(p.lost_timeout_s + 0.01)).has_pose());
  // The next measurement starts a new track at once.
  const Pose back = make_pose(Eigen::Vector3d(0.9, 0.1, 0), Eigen::Quaterniond::Identity());
  EXPECT_EQ(f.update(t0 + s_to_ns(1.0), back, noise_cov(sp, sr)), UpdateResult::Initialized);
  EXPECT_EQ(f.predict(t0 + s_to_ns(1.0)).state, TrackState::Tracking);
  EXPECT_TRUE(f.predict(t0 + s_to_ns(1.0)).pose.isApprox(back, 1e-9));
}
