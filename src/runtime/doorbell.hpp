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
// few per mille of a core per stage. The default, 100 µs, covers a successor
// that hands over within ~40 µs even when the virtual CPU under either thread
// is stalled by its host for a typical 20–50 µs meanwhile; see
// profiling/runtime.md for the choice. `waits()` counts how waits ended: a
// ring caught spinning (the cheap case), a ring that had to wake the sleeper
// (what sets a hand-off's tail latency), or a timeout.
//
// Asked to (`follow_cadence(true)`), the doorbell learns its producers' rhythm
// (`Cadence`, from the time stamped on each ring; only then does a ring read
// the clock) and, when the rhythm is steady (a camera), moves the spin to
// where the next ring is due: it sleeps until `guard` before
// (and earlier by how late its timed sleeps wake), spins until `guard` after,
// and only then sleeps for good. A ring that comes early still wakes the
// sleeper, so nothing is ever later than without the cadence; one that comes
// on time finds the consumer awake. Following is off by default: on the 2-core
// virtual machines we measure on it lowers a periodic hand-off's p50 by
// 0.5–1.5 µs but not its p99 (which stayed at or above a plain futex wake's),
// for 2–4× the spinning (profiling/runtime.md, session 4).
#pragma once

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cstdint>

// lightweightsemaphore.h relies on macros that concurrentqueue.h defines.
#include <concurrentqueue/concurrentqueue.h>
#include <concurrentqueue/lightweightsemaphore.h>

#include "runtime/cadence.hpp"
#include "runtime/single_writer.hpp"
#include "runtime/time.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace arfluid {

// How a Doorbell's waits ended, counted by the waiting thread.
struct DoorbellWaits {
  std::uint64_t caught_spinning = 0;  // rung before or while spinning
  std::uint64_t woken = 0;            // rung while asleep in the kernel
  std::uint64_t timed_out = 0;
};

class Doorbell {
 public:
  static constexpr std::int64_t kDefaultSpinNs = 100'000;

  explicit Doorbell(std::int64_t spin_ns = kDefaultSpinNs) : spin_ns_(spin_ns), sema_(0, 0) {}
  Doorbell(const Doorbell&) = delete;
  Doorbell& operator=(const Doorbell&) = delete;

  // Learn the producers' cadence and spin across the moment it says the next
  // ring is due (see above).
  void follow_cadence(bool on) noexcept { follow_cadence_.store(on, std::memory_order_relaxed); }
  bool follows_cadence() const noexcept { return follow_cadence_.load(std::memory_order_relaxed); }

  // Wakes the waiter. When it follows the cadence, stamps the ring's time
  // first (what the cadence learns from: when the producer rang, not when the
  // consumer got round to looking).
  void ring() noexcept {
    if (follows_cadence()) rung_ns_.store(now_ns(), std::memory_order_relaxed);
    sema_.signal();  // releases the stamp to the waiter's tryWait
  }

  // Returns true when rung (every pending ring is consumed), false on timeout.
  bool wait_for(std::int64_t timeout_ns) noexcept {
    const std::int64_t start = now_ns();
    const std::int64_t deadline = start + timeout_ns;
    if (sema_.availableApprox() > 0 && sema_.tryWait()) return arrived(caught_spinning_);  // rang while we were busy
    std::int64_t spin_from = start;
    std::int64_t spin_to = start + std::min(spin_ns_, timeout_ns);
    if (follows_cadence() && cadence_.locked() && cadence_.window_close_ns() > start) {
      spin_from = std::max(start, cadence_.window_open_ns());
      spin_to = std::max(spin_to, cadence_.window_close_ns());
    }
    spin_from = std::min(spin_from, deadline);
    spin_to = std::min(spin_to, deadline);
    if (spin_from > start) {
      if (sleep_until(spin_from)) return arrived(woken_);
      cadence_.woke_late(now_ns() - spin_from);
    }
    for (std::int64_t t = now_ns(); t < spin_to; t = now_ns()) {
      for (int i = 0; i < 32; ++i) {
        if (sema_.availableApprox() > 0 && sema_.tryWait()) return arrived(caught_spinning_);
        relax();
      }
      // On 2 cores the producer often wakes on this very core: let it run
      // (a no-op when nothing else is runnable here), or it waits out our spin.
      sched_yield();
    }
    if (sleep_until(deadline)) return arrived(woken_);
    add_single_writer(timed_out_, std::uint64_t{1});
    return false;
  }

  // Readable from any thread; exact once the waiting thread is joined.
  DoorbellWaits waits() const noexcept {
    return {caught_spinning_.load(std::memory_order_relaxed), woken_.load(std::memory_order_relaxed),
            timed_out_.load(std::memory_order_relaxed)};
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
  bool arrived(std::atomic<std::uint64_t>& how) noexcept {
    if (follows_cadence()) cadence_.observe(rung_ns_.load(std::memory_order_relaxed));
    add_single_writer(how, std::uint64_t{1});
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
  // Read by producers on every ring; the stamp written by them, read by the waiter.
  alignas(64) std::atomic<bool> follow_cadence_{false};
  std::atomic<std::int64_t> rung_ns_{0};
  moodycamel::LightweightSemaphore sema_;
  Cadence cadence_;
  std::atomic<std::uint64_t> caught_spinning_{0}, woken_{0}, timed_out_{0};
};

}  // namespace arfluid
