// FixedRateLoop: the schedule of a fixed-rate stage (the simulation), drift-free.
//
// Step k is due at t_k = t0 + k * period on the monotonic clock; times are
// computed from k, never accumulated, so the loop cannot drift. The loop only
// decides; the caller sleeps until `Tick::t_ns`, runs the step (which is told
// its own t_k: the sim samples the tool pose at t_k, not at "now"), and asks for
// the next tick with the time the step finished.
//
// A step is *late* when it finishes after the next step was due (it overran its
// period). What happens to the grid points that passed meanwhile is the
// Overrun policy:
//   kCatchUp  run them back to back, each with its own t_k, so simulated time
//             keeps pace with real time; at most `max_catch_up` of them: older
//             ones beyond that are skipped, so a long stall cannot snowball.
//   kSkip     skip every grid point already passed; the next step is the first
//             one still in the future.
// Skipped grid points are counted; a skipped step never runs.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>

namespace arfluid {

enum class Overrun : std::uint8_t { kCatchUp, kSkip };

class FixedRateLoop {
 public:
  struct Options {
    std::int64_t period_ns = 8'333'333;  // 120 Hz
    Overrun overrun = Overrun::kCatchUp;
    std::int64_t max_catch_up = 4;  // kCatchUp: most missed steps run back to back
  };

  struct Tick {
    std::int64_t index = 0;  // k
    std::int64_t t_ns = 0;   // t_k: when the step is due, and the time it simulates
  };

  explicit FixedRateLoop(Options o) : o_(o) {
    if (o_.period_ns <= 0) throw std::invalid_argument("FixedRateLoop period must be positive");
    if (o_.max_catch_up < 0) throw std::invalid_argument("FixedRateLoop max_catch_up must be >= 0");
  }

  // Sets t0 and forgets any earlier run. The first tick is step 0 at t0.
  void start(std::int64_t t0_ns) noexcept {
    t0_ns_ = t0_ns;
    next_ = 0;
    ran_ = late_ = skipped_ = 0;
    started_ = false;
  }

  // The step to run next, given that the previous one (if any) finished at
  // `now_ns`. The caller waits until the tick's t_ns (already passed when
  // catching up) and then runs it.
  Tick next(std::int64_t now_ns) noexcept {
    if (started_ && now_ns > time_of(next_)) ++late_;  // the step just run overran its period
    started_ = true;
    // Grid points from next_ whose time is already past (t_k < now_ns).
    std::int64_t missed = 0;
    if (now_ns > t0_ns_) missed = std::max<std::int64_t>(0, (now_ns - t0_ns_ - 1) / o_.period_ns - next_ + 1);
    const std::int64_t keep = o_.overrun == Overrun::kSkip ? 0 : o_.max_catch_up;
    const std::int64_t skip = std::max<std::int64_t>(0, missed - keep);
    skipped_ += static_cast<std::uint64_t>(skip);
    next_ += skip;
    const Tick t{next_, time_of(next_)};
    ++next_;
    ++ran_;
    return t;
  }

  std::int64_t time_of(std::int64_t k) const noexcept { return t0_ns_ + k * o_.period_ns; }
  std::int64_t period_ns() const noexcept { return o_.period_ns; }
  std::int64_t t0_ns() const noexcept { return t0_ns_; }
  std::uint64_t steps() const noexcept { return ran_; }      // ticks handed out
  std::uint64_t late() const noexcept { return late_; }      // steps that overran their period
  std::uint64_t skipped() const noexcept { return skipped_; }  // grid points never run

 private:
  Options o_;
  std::int64_t t0_ns_ = 0;
  std::int64_t next_ = 0;
  std::uint64_t ran_ = 0;
  std::uint64_t late_ = 0;
  std::uint64_t skipped_ = 0;
  bool started_ = false;
};

}  // namespace arfluid
