// PoseHistory: exact on samples, interpolation midway on a known rotation,
// bounded prediction, the ring's capacity and order rules.
#include <gtest/gtest.h>

#include <cmath>

#include "tracking/pose_history.hpp"

using namespace arfluid;
using namespace arfluid::tracking;

namespace {

Pose about_z(double angle, const Eigen::Vector3d& t) {
  return make_pose(t, Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ())));
}

}  // namespace

TEST(PoseHistory, ExactOnSamplesInterpolatedBetween) {
  PoseHistory<8> h;
  EXPECT_EQ(h.at(0).answer, HistoryAnswer::None);
  const Pose a = about_z(0.0, {0, 0, 0}), b = about_z(1.2, {0.2, -0.1, 0.4});
  h.push(s_to_ns(1.0), a);
  h.push(s_to_ns(1.1), b);
  auto r = h.at(s_to_ns(1.0));
  EXPECT_EQ(r.answer, HistoryAnswer::Exact);
  EXPECT_TRUE(r.pose.isApprox(a));
  r = h.at(s_to_ns(1.1));
  EXPECT_EQ(r.answer, HistoryAnswer::Exact);
  EXPECT_TRUE(r.pose.isApprox(b));
  r = h.at(s_to_ns(1.05));
  EXPECT_EQ(r.answer, HistoryAnswer::Interpolated);
  EXPECT_TRUE(r.pose.isApprox(about_z(0.6, {0.1, -0.05, 0.2}), 1e-9));  // half the angle, half the way
  r = h.at(s_to_ns(1.075));
  EXPECT_NEAR(Eigen::AngleAxisd(r.pose.linear()).angle(), 0.9, 1e-9);
  EXPECT_EQ(h.at(s_to_ns(0.9)).answer, HistoryAnswer::None);  // before the oldest
}

TEST(PoseHistory, PredictionIsBounded) {
  PoseHistory<8> h(s_to_ns(0.1));
  PoseSample s;
  s.t_ns = s_to_ns(2.0);
  s.pose = about_z(0.0, {0, 0, 0});
  s.velocity = {1.0, 0, 0};
  s.angular_velocity = {0, 0, 2.0};
  h.push(s);
  auto r = h.at(s_to_ns(2.05));
  EXPECT_EQ(r.answer, HistoryAnswer::Predicted);
  EXPECT_NEAR(r.pose.translation().x(), 0.05, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(r.pose.linear()).angle(), 0.1, 1e-9);
  EXPECT_EQ(r.newest_age_ns, s_to_ns(0.05));
  EXPECT_EQ(h.at(s_to_ns(2.1)).answer, HistoryAnswer::Predicted);
  EXPECT_EQ(h.at(s_to_ns(2.1) + 1).answer, HistoryAnswer::None);  // past the bound: not known
}

TEST(PoseHistory, RingKeepsTheNewestInOrder) {
  PoseHistory<4> h;
  for (int i = 0; i < 10; ++i) h.push(s_to_ns(i * 0.1), about_z(0.1 * i, {0.01 * i, 0, 0}));
  EXPECT_EQ(h.size(), 4u);
  EXPECT_EQ(h.oldest().t_ns, s_to_ns(0.6));
  EXPECT_EQ(h.at(s_to_ns(0.5)).answer, HistoryAnswer::None);
  EXPECT_NEAR(h.at(s_to_ns(0.75)).pose.translation().x(), 0.075, 1e-12);
  EXPECT_FALSE(h.push(s_to_ns(0.2), Pose::Identity()));  // older than the newest: dropped
  EXPECT_TRUE(h.push(s_to_ns(0.9), about_z(0, {1, 2, 3})));  // same time: replaces
  EXPECT_TRUE(h.at(s_to_ns(0.9)).pose.isApprox(about_z(0, {1, 2, 3})));
}
