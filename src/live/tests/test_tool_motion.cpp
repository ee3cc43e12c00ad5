// ToolMotion: the sim stage's tool pose at each step's own time.
#include <gtest/gtest.h>

#include <cmath>

#include "capture/synthetic_camera.hpp"
#include "live/tool_motion.hpp"

namespace arfluid::live {
namespace {

constexpr double kCameraFps = 30.0;
constexpr double kSimRate = 120.0;

std::int64_t frame_ns(int n) { return std::llround(n * 1e9 / kCameraFps); }
std::int64_t step_ns(int k) { return std::llround(k * 1e9 / kSimRate); }

// A sample as the filter would give it: the true pose and its velocities (central differences).
tracking::PoseSample truth_sample(const capture::SyntheticScript& s, std::int64_t t_ns) {
  const double t = ns_to_s(t_ns), d = 1e-4;
  const Pose a = s.T_world_tool(t - d), b = s.T_world_tool(t + d);
  const Eigen::AngleAxisd turn(b.linear() * a.linear().transpose());
  return {t_ns, s.T_world_tool(t), (b.translation() - a.translation()) / (2 * d), turn.axis() * turn.angle() / (2 * d)};
}

TEST(ToolMotion, StepsBetweenCameraFramesFollowTheTrueTrajectoryNotAStaircase) {
  const capture::SyntheticScript script = capture::SyntheticScript::preset("fast", "test");
  ToolMotion motion;
  double worst_m = 0, staircase_m = 0;
  int k = 1;
  for (int n = 0; n <= 90; ++n) {
    motion.push(truth_sample(script, frame_ns(n)));
    for (; step_ns(k) <= frame_ns(n); ++k) {
      const ToolAt a = motion.at(step_ns(k));
      if (n == 0) continue;
      ASSERT_TRUE(a.phase == ToolPhase::kFollowing || a.phase == ToolPhase::kReturning) << k;
      EXPECT_NE(a.answer, tracking::HistoryAnswer::Predicted) << "lock-step steps never run past the newest frame";
      const Eigen::Vector3d truth = script.T_world_tool(ns_to_s(step_ns(k))).translation();
      worst_m = std::max(worst_m, (a.T_world_tool.translation() - truth).norm());
      // What holding the previous frame's pose would have been off by.
      staircase_m = std::max(staircase_m, (script.T_world_tool(ns_to_s(frame_ns(n - 1))).translation() - truth).norm());
    }
  }
  EXPECT_LT(worst_m, 0.003);
  EXPECT_GT(staircase_m, 0.01) << "the trajectory is fast enough that a staircase would fail the 3 mm bound";
}

TEST(ToolMotion, PredictsAtMostTheBoundThenHoldsThenParksThenReturns) {
  const capture::SyntheticScript script = capture::SyntheticScript::preset("fast", "test");
  ToolMotion::Params p;
  p.max_prediction_ns = s_to_ns(0.05);
  p.lost_timeout_ns = s_to_ns(0.5);
  ToolMotion motion(p);
  EXPECT_EQ(motion.at(0).phase, ToolPhase::kNone);
  for (int n = 0; n <= 10; ++n) motion.push(truth_sample(script, frame_ns(n)));
  EXPECT_EQ(motion.at(frame_ns(10)).phase, ToolPhase::kReturning) << "first seen: placed, not swept";

  // Prediction follows the filter's velocity, never further than the bound.
  const tracking::PoseSample last = truth_sample(script, frame_ns(10));
  const ToolAt ahead = motion.at(frame_ns(10) + s_to_ns(0.04));
  EXPECT_EQ(ahead.phase, ToolPhase::kFollowing);
  EXPECT_EQ(ahead.answer, tracking::HistoryAnswer::Predicted);
  EXPECT_LE(ahead.ahead_ns, p.max_prediction_ns);
  EXPECT_NEAR((ahead.T_world_tool.translation() - last.pose.translation() - 0.04 * last.velocity).norm(), 0.0, 1e-9);

  // Past the bound the tool stops where it was last put.
  const ToolAt held = motion.at(frame_ns(10) + s_to_ns(0.1));
  EXPECT_EQ(held.phase, ToolPhase::kHeld);
  EXPECT_TRUE(held.T_world_tool.isApprox(ahead.T_world_tool));
  EXPECT_TRUE(held.velocity.isZero());

  // Lost for longer than the timeout: taken out.
  EXPECT_EQ(motion.at(frame_ns(10) + s_to_ns(0.49)).phase, ToolPhase::kHeld);
  EXPECT_EQ(motion.at(frame_ns(10) + s_to_ns(0.51)).phase, ToolPhase::kParked);
  EXPECT_EQ(motion.at(frame_ns(10) + s_to_ns(1.5)).phase, ToolPhase::kParked);

  // A new measurement puts it back by placement, then it follows again.
  motion.push(truth_sample(script, frame_ns(60)));
  const ToolAt back = motion.at(frame_ns(60));
  EXPECT_EQ(back.phase, ToolPhase::kReturning);
  EXPECT_EQ(back.answer, tracking::HistoryAnswer::Exact);
  motion.push(truth_sample(script, frame_ns(61)));
  EXPECT_EQ(motion.at(frame_ns(61) - 1000).phase, ToolPhase::kFollowing);
}

}  // namespace
}  // namespace arfluid::live
