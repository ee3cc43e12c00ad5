#include "live/tool_motion.hpp"

namespace arfluid::live {

const char* to_string(ToolPhase p) {
  switch (p) {
    case ToolPhase::kNone: return "none";
    case ToolPhase::kFollowing: return "following";
    case ToolPhase::kHeld: return "held";
    case ToolPhase::kParked: return "parked";
    case ToolPhase::kReturning: return "returning";
  }
  return "?";
}

ToolAt ToolMotion::at(std::int64_t t_ns) noexcept {
  ToolAt out;
  const tracking::HistoryResult r = history_.at(t_ns);
  if (r.answer != tracking::HistoryAnswer::None) {
    // First seen, or back after being taken out: put in place, not swept there.
    out.phase = phase_ == ToolPhase::kParked || phase_ == ToolPhase::kNone ? ToolPhase::kReturning
                                                                          : ToolPhase::kFollowing;
    out.answer = r.answer;
    out.T_world_tool = r.pose;
    out.velocity = r.velocity;
    out.angular_velocity = r.angular_velocity;
    out.ahead_ns = r.newest_age_ns;
    last_ = r.pose;
    phase_ = ToolPhase::kFollowing;
    return out;
  }
  if (phase_ == ToolPhase::kNone) return out;  // never seen
  out.ahead_ns = history_.empty() ? 0 : t_ns - history_.newest().t_ns;
  out.T_world_tool = last_;
  phase_ = out.ahead_ns > p_.lost_timeout_ns ? ToolPhase::kParked : ToolPhase::kHeld;
  out.phase = phase_;
  return out;
}

}  // namespace arfluid::live
