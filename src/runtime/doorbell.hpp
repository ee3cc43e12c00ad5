// How an idle stage thread waits for work without burning a core.
//
// Producers `ring()` after they hand a value over; the consumer, finding
// nothing to do, `wait_for()`s. Waiting first spins for a short, bounded time
// (a hand-off that comes within it costs no system call and no wake-up), then
// sleeps in the kernel (futex, through moodycamel's LightweightSemaphore) until
// rung or timed out. Rings are counted, so none is lost between the consumer's
// last poll and its sleep; after a wake the consumer swallows every pending
// ring at once and then polls its inputs, which is what makes that safe.
// `ring()` is one atomic add, plus one futex wake when the consumer sleeps.
// The spin costs at most `spin_ns` of CPU per idle period: at camera rates a
// few per mille of a core per stage; see profiling/runtime.md for the choice.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstdint>

// lightweightsemaphore.h relies on macros that concurrentqueue.h defines.
#include <concurrentqueue/concurrentqueue.h>
#include <concurrentqueue/lightweightsemaphore.h>

#include "runtime/time.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace arfluid {

class Doorbell {
 public:
  static constexpr std::int64_t kDefaultSpinNs = 50'000;

  explicit Doorbell(std::int64_t spin_ns = kDefaultSpinNs) : spin_ns_(spin_ns), sema_(0, 0) {}
  Doorbell(const Doorbell&) = delete;
  Doorbell& operator=(const Doorbell&) = delete;

  void ring() noexcept { sema_.signal(); }

  // Returns true when rung (every pending ring is consumed), false on timeout.
  bool wait_for(std::int64_t timeout_ns) noexcept {
    const std::int64_t start = now_ns();
    const std::int64_t spin_end = start + std::min(spin_ns_, timeout_ns);
    for (std::int64_t t = start; t < spin_end; t = now_ns()) {
      for (int i = 0; i < 32; ++i) {
        if (sema_.availableApprox() > 0 && sema_.tryWait()) return drain();
        relax();
      }
    }
    const std::int64_t left_us = std::max<std::int64_t>((start + timeout_ns - now_ns()) / 1000, 0);
    return sema_.wait(left_us) ? drain() : false;
  }

 private:
  bool drain() noexcept {
    while (sema_.tryWaitMany(1 << 20) > 0) {
    }
    return true;
  }
  static void relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
  }

  std::int64_t spin_ns_;
  moodycamel::LightweightSemaphore sema_;
};

}  // namespace arfluid
