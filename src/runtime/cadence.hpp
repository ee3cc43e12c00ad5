// The rhythm of a periodic producer, learnt from the times its items arrive.
//
// A camera delivers frames on a clock (30–120 Hz, with some jitter); the
// stage that takes them sleeps in between. Waking a sleeping thread costs a
// futex wake and, on a virtual machine, the scheduling of an idle virtual CPU:
// 20–35 µs at the 99th percentile on the 2-core machines we run on, whatever
// the queue. A consumer that knows when the next item is due can sleep until
// just before it and spin across the moment it comes, so the item finds it
// awake: the hand-off then costs what a spinning consumer's does (a few µs),
// at the price of 2·guard of spinning per period (0.5 % of a core at 30 Hz).
//
// The window opens early by how late the consumer's timed sleeps have been
// waking (`woke_late()`: a decaying maximum, since a virtual CPU's timer
// wake-up is itself 10–100 µs late at times), so the consumer is awake when the
// window opens rather than some time after.
//
// `observe()` takes the time each arrival was seen by a waiting consumer. The
// period and the mean absolute deviation (jitter) of the intervals are running
// averages over the last ~8 intervals; the cadence is *locked* when at least 8
// intervals were seen and the jitter is below 1/8 of the period. An interval
// more than a quarter period off (a dropped frame, a thread that was not
// scheduled in time) is an outlier: it leaves the period alone and moves the
// jitter by at most 1/32 period, so one does not lose the lock; four in a row
// mean the rhythm changed, and it is learnt afresh. `lose()` says an
// arrival's time is unknown (it was already waiting when the consumer looked),
// so the next interval is not measured.
#pragma once

#include <algorithm>
#include <cstdint>

namespace arfluid {

class Cadence {
 public:
  static constexpr int kLockIntervals = 8;
  static constexpr std::int64_t kMinPeriodNs = 200'000;        // faster producers find the consumer spinning anyway
  static constexpr std::int64_t kMaxPeriodNs = 1'000'000'000;
  static constexpr std::int64_t kGuardFloorNs = 50'000;

  void observe(std::int64_t t_ns) noexcept {
    if (last_ns_ != 0) {
      const double interval = static_cast<double>(t_ns - last_ns_);
      if (intervals_ == 0) {
        period_ns_ = interval;
        jitter_ns_ = interval / 4;  // unknown yet: start unlocked
        intervals_ = 1;
      } else {
        const double deviation = interval > period_ns_ ? interval - period_ns_ : period_ns_ - interval;
        const bool outlier = deviation > period_ns_ / 4;
        outliers_in_row_ = outlier ? outliers_in_row_ + 1 : 0;
        if (outliers_in_row_ >= 4) {
          intervals_ = 0;  // a new rhythm: learn it from the next interval
          outliers_in_row_ = 0;
        } else {
          if (!outlier) period_ns_ += (interval - period_ns_) / 8;
          jitter_ns_ += (std::min(deviation, period_ns_ / 4) - jitter_ns_) / 8;
          intervals_ = std::min(intervals_ + 1, kLockIntervals);
        }
      }
    }
    last_ns_ = t_ns;
  }
  void lose() noexcept { last_ns_ = 0; }

  bool locked() const noexcept {
    return last_ns_ != 0 && intervals_ >= kLockIntervals && period_ns_ >= kMinPeriodNs &&
           period_ns_ <= kMaxPeriodNs && jitter_ns_ < period_ns_ / 8;
  }
  // Where to be awake for the next arrival: from window_open_ns() (sleep until
  // then) to window_close_ns() (then sleep until rung).
  std::int64_t window_open_ns() const noexcept { return expected_ns() - guard_ns() - late_ns_; }
  std::int64_t window_close_ns() const noexcept { return expected_ns() + guard_ns(); }
  std::int64_t expected_ns() const noexcept { return last_ns_ + static_cast<std::int64_t>(period_ns_); }
  std::int64_t guard_ns() const noexcept {
    return std::min(kGuardFloorNs + static_cast<std::int64_t>(4 * jitter_ns_), static_cast<std::int64_t>(period_ns_ / 4));
  }
  // A timed sleep meant to end at t ended `late_ns` after it.
  void woke_late(std::int64_t late_ns) noexcept {
    late_ns_ = std::min(std::max(late_ns, late_ns_ - late_ns_ / 64), static_cast<std::int64_t>(period_ns_ / 4));
  }
  double period_ns() const noexcept { return period_ns_; }
  double jitter_ns() const noexcept { return jitter_ns_; }
  std::int64_t late_ns() const noexcept { return late_ns_; }

 private:
  std::int64_t last_ns_ = 0;  // 0: the last arrival's time is unknown
  double period_ns_ = 0;
  double jitter_ns_ = 0;
  std::int64_t late_ns_ = 0;
  int intervals_ = 0;
  int outliers_in_row_ = 0;
};

}  // namespace arfluid
