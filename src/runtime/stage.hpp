// Stage: one pipeline stage running its work function on its own named thread.
//
// The thread calls `body(ctx)` in a loop. The body does one unit of work (pops
// an item and handles it, or takes one camera frame, or runs one fixed-rate
// step) and returns true, or returns false when it found nothing to do; then
// the thread sleeps on the stage's Doorbell, which its input queues ring, until
// woken or `idle_timeout_ns` passes. Stages meet only through queues and
// mailboxes, so a pipeline is stages plus the queues between them.
//
// Stopping (`stop()`, also from the destructor) never deadlocks: no hand-off
// ever blocks a producer, and stop only asks, wakes and joins. What happens to
// queued input is the stage's StopPolicy:
//   kDrain    the body keeps running until it reports no work (its inputs are
//             empty) or `drain_timeout_ns` passes; ctx.stopping() is true, so a
//             source stops producing and a sleeper stops sleeping. Anything
//             still queued after the timeout is discarded as below.
//   kDiscard  the item in hand is finished, then `discard()` empties the inputs
//             and what it threw away is counted as dropped.
// Stop upstream stages first (Pipeline does) so a drain has an end.
// If the body throws, the stage stops and keeps the exception for
// rethrow_if_failed(); failed() tells a monitor without taking it.
//
// Counters are written by the stage thread only and readable from any thread.
// start() and stop() are for one controlling thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <utility>

#include "runtime/cache_line.hpp"
#include "runtime/doorbell.hpp"
#include "runtime/single_writer.hpp"
#include "runtime/time.hpp"

namespace arfluid {

class TraceBuffer;

enum class StopPolicy : std::uint8_t { kDrain, kDiscard };

struct StageCounters {
  std::uint64_t in = 0;       // items taken from inputs
  std::uint64_t out = 0;      // items handed on
  std::uint64_t dropped = 0;  // items this stage threw away (full output, discarded on stop)
  std::int64_t busy_ns = 0;   // time spent in work that did something, not sleeping
  std::uint64_t wakeups = 0;  // times the thread slept and woke
};

class StageContext {
 public:
  void count_in(std::uint64_t n = 1) noexcept { add_single_writer(hot_.in, n); }
  void count_out(std::uint64_t n = 1) noexcept { add_single_writer(hot_.out, n); }
  void count_dropped(std::uint64_t n = 1) noexcept { add_single_writer(hot_.dropped, n); }

  // True once stop() was called: a source should stop producing.
  bool stopping() const noexcept { return stop_requested_.load(std::memory_order_acquire); }
  // Sleeps until `t_ns` on the monotonic clock, waking early on stop; returns
  // false when stopping. Sleep is not counted as busy time.
  bool sleep_until(std::int64_t t_ns) noexcept;

  // This stage's trace buffer, or nullptr when tracing is off.
  TraceBuffer* trace() const noexcept { return trace_; }
  const std::string& name() const noexcept { return name_; }
  Doorbell& doorbell() noexcept { return doorbell_; }

 private:
  friend class Stage;
  StageContext(std::string name, std::int64_t doorbell_spin_ns, bool follow_cadence)
      : name_(std::move(name)), doorbell_(doorbell_spin_ns) {
    doorbell_.follow_cadence(follow_cadence);
  }

  // Written by the stage thread on every item: one line, apart from the flags.
  struct alignas(kCacheLineBytes) Hot {
    std::atomic<std::uint64_t> in{0};
    std::atomic<std::uint64_t> out{0};
    std::atomic<std::uint64_t> dropped{0};
    std::atomic<std::int64_t> busy_ns{0};
    std::atomic<std::uint64_t> wakeups{0};
  };
  static_assert(sizeof(Hot) == kCacheLineBytes);

  Hot hot_;
  alignas(kCacheLineBytes) std::atomic<bool> stop_requested_{false};
  std::int64_t slept_ns_ = 0;  // during the current body call; stage thread only
  TraceBuffer* trace_ = nullptr;
  std::string name_;
  Doorbell doorbell_;
};

class Stage {
 public:
  using Body = std::function<bool(StageContext&)>;
  using Discard = std::function<std::uint64_t()>;  // empties the inputs, returns how many

  struct Options {
    std::string name;                       // thread name (first 15 characters reach the OS)
    StopPolicy on_stop = StopPolicy::kDrain;
    std::int64_t drain_timeout_ns = 1'000'000'000;
    std::int64_t idle_timeout_ns = 50'000'000;  // a body with unrung inputs is polled this often
    std::int64_t doorbell_spin_ns = Doorbell::kDefaultSpinNs;  // busy-wait before sleeping when idle
    bool follow_cadence = false;  // spin where a periodic producer's next ring is due (Doorbell)
  };

  Stage(Options options, Body body, Discard discard = {});
  ~Stage();
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;

  // Starts the thread (no-op when running). Throws std::system_error if the OS refuses.
  void start();
  // Asks the thread to stop by its policy, wakes it and joins it. Idempotent.
  void stop();
  void stop(StopPolicy policy);
  bool running() const noexcept { return thread_.joinable(); }

  // Rings when the thread should look for work; connect input queues to it.
  Doorbell& doorbell() noexcept { return ctx_.doorbell_; }
  // Record into this buffer from the next start on (nullptr: off).
  void set_trace(TraceBuffer* buffer) noexcept { ctx_.trace_ = buffer; }

  StageCounters counters() const noexcept;
  const std::string& name() const noexcept { return options_.name; }
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }
  // Rethrows the exception that stopped the body, if any (after stop()).
  void rethrow_if_failed() const;

 private:
  void run() noexcept;
  bool run_body();

  Options options_;
  Body body_;
  Discard discard_;
  StageContext ctx_;
  StopPolicy stop_policy_;
  std::thread thread_;
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
};

}  // namespace arfluid
