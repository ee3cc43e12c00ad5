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
// `observe()` takes the time of each arrival: when the producer rang (the
// Doorbell stamps its rings), not when the consumer saw it, so a consumer that
// was busy or slow to wake does not blur the rhythm it learns. The
// period and the mean absolute deviation (jitter) of the intervals are running
// averages over the last ~8 intervals; the cadence is *locked* when at least 8
// intervals were seen and the jitter is below 1/8 of the period. An interval
// more than a quarter period off (a dropped frame, a thread that was not
// scheduled in time) is an outlier: it leaves the period alone and moves the
// jitter by at most 1/32 period, so one does not lose the lock; four in a row
// mean the rhythm changed, and it is learnt afresh. `lose()` says an
// arrival's time is unknown, so the next interval is not measured.
//
// The next arrival is expected on the producer's grid, not one period after
// the last arrival: a producer's timed sleep never ends early and sometimes
// ends late, so one late arrival must not move the window late for the next,
// on-time one (which would then come before the window opens and find the
// consumer asleep). The grid's phase follows arrivals asymmetrically: an
// arrival earlier than the grid point moves it half the way, a later one a
// sixteenth. One more than a quarter period late counts as a quarter period
// late (a stalled thread, not a new phase); the second such in a row, or one
// more than a quarter period early, re-anchors the grid on it. How late
// arrivals have been on the grid (a decaying maximum, at most a quarter
// period) keeps the window open after the expected time, so a late one still
// finds the consumer spinning; that costs spinning only when an arrival really
// is late, since an arrival ends the wait.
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
    if (t_ns <= last_ns_) return;  // no later than the last: the same arrival
    follow_grid(t_ns);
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
          arrived_late_ns_ = 0;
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
  std::int64_t window_close_ns() const noexcept { return expected_ns() + guard_ns() + arrived_late_ns_; }
  // The grid point after the last arrival.
  std::int64_t expected_ns() const noexcept { return grid_ns_ + static_cast<std::int64_t>(period_ns_); }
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
  // How late arrivals have come after their grid point (a decaying maximum).
  std::int64_t arrived_late_ns() const noexcept { return arrived_late_ns_; }

 private:
  // Moves the grid to the arrival at t (see the header comment); dropped
  // arrivals are whole periods skipped.
  void follow_grid(std::int64_t t_ns) noexcept {
    const auto period = static_cast<std::int64_t>(period_ns_);
    if (grid_ns_ == 0 || intervals_ == 0 || period <= 0) {
      grid_ns_ = t_ns;
      return;
    }
    std::int64_t point = grid_ns_ + period;
    const std::int64_t behind = t_ns - point;
    point += period * ((behind + (behind >= 0 ? period / 2 : -period / 2)) / period);
    const std::int64_t raw_off = t_ns - point;
    const std::int64_t off = std::min(raw_off, period / 4);
    late_in_row_ = raw_off > period / 4 ? late_in_row_ + 1 : 0;
    if (off < -period / 4 || late_in_row_ >= 2) {
      grid_ns_ = t_ns;  // far earlier than the grid, or late twice running: a new phase
      late_in_row_ = 0;
      return;
    }
    grid_ns_ = point + (off < 0 ? off / 2 : off / 16);
    arrived_late_ns_ = std::max(off, arrived_late_ns_ - arrived_late_ns_ / 64);
  }

  std::int64_t last_ns_ = 0;  // 0: the last arrival's time is unknown
  std::int64_t grid_ns_ = 0;  // the producer's grid point nearest the last arrival
  std::int64_t arrived_late_ns_ = 0;
  int late_in_row_ = 0;
  double period_ns_ = 0;
  double jitter_ns_ = 0;
  std::int64_t late_ns_ = 0;
  int intervals_ = 0;
  int outliers_in_row_ = 0;
};

}  // namespace arfluid
