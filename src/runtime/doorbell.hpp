// How an idle stage thread waits for work without burning a core.
//
// Producers `ring()` after they hand a value over; the consumer, finding
// nothing to do, `wait_for()`s. Waiting spins briefly on the count (a hand-off
// that arrives within the spin window costs no system call), then sleeps in the
// kernel (futex through moodycamel's LightweightSemaphore) until rung or timed
// out. Rings are counted, so none is lost between the consumer's last poll and
// its sleep; after a wake the consumer swallows every pending ring at once and
// then polls its inputs, which is what makes that safe. `ring()` is one atomic
// add unless the consumer is asleep, when it is one futex wake.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstdint>

// lightweightsemaphore.h relies on macros that concurrentqueue.h defines.
#include <concurrentqueue/concurrentqueue.h>
#include <concurrentqueue/lightweightsemaphore.h>

namespace arfluid {

class Doorbell {
 public:
  // `spins` bounds the busy-wait before sleeping (each spin is one relaxed
  // load, a few ns); see profiling/runtime.md for how the default was chosen.
  static constexpr int kDefaultSpins = 4000;

  explicit Doorbell(int spins = kDefaultSpins) : sema_(0, spins) {}
  Doorbell(const Doorbell&) = delete;
  Doorbell& operator=(const Doorbell&) = delete;

  void ring() noexcept { sema_.signal(); }

  // Returns true when rung (every pending ring is consumed), false on timeout.
  bool wait_for(std::int64_t timeout_ns) noexcept {
    const std::int64_t timeout_us = std::max<std::int64_t>(timeout_ns / 1000, 0);
    if (!sema_.wait(timeout_us)) return false;
    while (sema_.tryWaitMany(1 << 20) > 0) {
    }
    return true;
  }

 private:
  moodycamel::LightweightSemaphore sema_;
};

}  // namespace arfluid
