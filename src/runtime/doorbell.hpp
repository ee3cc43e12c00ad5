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
//
// When the rings come in a steady rhythm (a camera), the doorbell learns it
// (`Cadence`) and moves the spin to where the next ring is due: it sleeps until
// `guard` before (and earlier by how late its timed sleeps wake), spins until
// `guard` after, and only then sleeps for good. A
// ring that comes early still wakes the sleeper, so nothing is ever later than
// without the cadence; one that comes on time finds the consumer awake.
#pragma once

#include <sched.h>

#include <algorithm>
#include <cassert>
#include <cstdint>

// lightweightsemaphore.h relies on macros that concurrentqueue.h defines.
#include <concurrentqueue/concurrentqueue.h>
#include <concurrentqueue/lightweightsemaphore.h>

#include "runtime/cadence.hpp"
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
    const std::int64_t deadline = start + timeout_ns;
    if (sema_.availableApprox() > 0 && sema_.tryWait()) {
      cadence_.lose();  // it rang while we were busy: when is unknown
      return drain();
    }
    std::int64_t spin_from = start;
    std::int64_t spin_to = start + std::min(spin_ns_, timeout_ns);
    if (cadence_.locked() && cadence_.window_close_ns() > start) {
      spin_from = std::max(start, cadence_.window_open_ns());
      spin_to = std::max(spin_to, cadence_.window_close_ns());
    }
    spin_from = std::min(spin_from, deadline);
    spin_to = std::min(spin_to, deadline);
    if (spin_from > start) {
      if (sleep_until(spin_from)) return arrived();
      cadence_.woke_late(now_ns() - spin_from);
    }
    for (std::int64_t t = now_ns(); t < spin_to; t = now_ns()) {
      for (int i = 0; i < 32; ++i) {
        if (sema_.availableApprox() > 0 && sema_.tryWait()) return arrived();
        relax();
      }
      // On 2 cores the producer often wakes on this very core: let it run
      // (a no-op when nothing else is runnable here), or it waits out our spin.
      sched_yield();
    }
    return sleep_until(deadline) ? arrived() : false;
  }

  // What the doorbell has learnt of its producers' rhythm. Only the waiting
  // thread may touch it; it may seed it (a driver that knows its frame rate).
  const Cadence& cadence() const noexcept { return cadence_; }
  Cadence& cadence() noexcept { return cadence_; }

 private:
  bool sleep_until(std::int64_t t_ns) noexcept {
    const std::int64_t left_us = std::max<std::int64_t>((t_ns - now_ns()) / 1000, 0);
    return sema_.wait(left_us);
  }
  bool arrived() noexcept {
    cadence_.observe(now_ns());
    return drain();
  }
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
  Cadence cadence_;
};

}  // namespace arfluid
