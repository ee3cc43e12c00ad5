// Where the tool is at a simulation step's own time, from the tracker's samples.
//
// The sim stage owns one ToolMotion. Samples the pose stage measured (filter
// state Tracking) go into a PoseHistory on media time; `at(t)` answers for a
// step ending at media time t:
//   kFollowing  the history interpolates between two camera frames, or
//               predicts past the newest by at most `max_prediction_ns`
//               (the filter's velocities carry it); pose and velocities given;
//   kHeld       the tool is lost for now: it stays where it was last placed,
//               at rest, for up to `lost_timeout_ns` past the newest sample;
//   kParked     lost for longer: the tool's solids are taken out of the tank
//               (the caller places them away without sweeping), until the next
//               measurement puts them back (kReturning, also a placement).
// So the liquid never sees a 30 Hz staircase, a prediction run away, or a
// solid swept across the tank when the tracker gives up and finds it again.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "runtime/pose.hpp"
#include "runtime/time.hpp"
#include "tracking/pose_history.hpp"

namespace arfluid::live {

enum class ToolPhase { kNone, kFollowing, kHeld, kParked, kReturning };
const char* to_string(ToolPhase p);

struct ToolAt {
  ToolPhase phase = ToolPhase::kNone;
  tracking::HistoryAnswer answer = tracking::HistoryAnswer::None;  // kFollowing: how
  Pose T_world_tool = Pose::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  std::int64_t ahead_ns = 0;  // t minus the newest sample (> 0: predicted that far)
};

class ToolMotion {
 public:
  struct Params {
    std::int64_t max_prediction_ns = s_to_ns(0.1);
    std::int64_t lost_timeout_ns = s_to_ns(0.5);
  };
  ToolMotion() : ToolMotion(Params{}) {}
  explicit ToolMotion(Params p) : p_(p), history_(p.max_prediction_ns) {}

  // A measured sample (media time). Older than the newest: ignored.
  void push(const tracking::PoseSample& s) noexcept { history_.push(s); }
  // The tool at media time t; advances the phase (call with increasing t).
  ToolAt at(std::int64_t t_ns) noexcept;

  ToolPhase phase() const noexcept { return phase_; }
  const Params& params() const noexcept { return p_; }

 private:
  Params p_;
  tracking::PoseHistory<64> history_;
  ToolPhase phase_ = ToolPhase::kNone;
  Pose last_ = Pose::Identity();
};

}  // namespace arfluid::live
