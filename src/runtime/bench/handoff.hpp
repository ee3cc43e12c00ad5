// Measurements of the runtime's hand-offs, shared by the Google Benchmark
// executables and `arfluid bench runtime`.
//
// Latency: a producer stage sends one time-stamped item, then idles for a
// random gap (so each hand-off finds the consumer idle, as a frame does); the
// consumer stage records receive time minus stamp. Or the producer sends on a
// fixed time grid, as a camera does, and the consumer's Doorbell may learn it. The transports compared are
// BoundedFifo and Mailbox (lock-free, Doorbell wake-up) and a std::mutex +
// std::deque queue, woken either by the same Doorbell (same waiting, different
// queue) or by a std::condition_variable (the classic blocking queue).
// Throughput: four Stage threads (source, two relays, sink) of empty work
// joined by three BoundedFifos, items/s delivered end to end.
#pragma once

#include <cstdint>
#include <string>

namespace arfluid::bench {

// kFutexWord is no transport but the floor under a sleeping consumer: one
// slot and a futex word, no queue and no spin (see handoff.cpp).
enum class Handoff { kFifo, kMailbox, kMutexDeque, kMutexCondvar, kFutexWord };
const char* to_string(Handoff h);

struct LatencyStats {
  std::size_t samples = 0;
  double p50_us = 0, p99_us = 0, max_us = 0, mean_us = 0;
  // Share of hand-offs whose ring had to wake the consumer from the kernel (the
  // Doorbell's count; these make the tail); -1 for the condition variable
  // and the futex word, which wait without it.
  double woken_pct = -1;
  // The consumer thread's CPU time over the counted hand-offs, in % of one
  // core: what its waiting (spinning, waking) costs.
  double consumer_cpu_pct = 0;
};

// Hand-offs at the start of every latency run that are made but not counted.
inline constexpr std::uint64_t kWarmupHandoffs = 16;

struct HandoffOptions {
  int samples = 20000;                // counted hand-offs, after kWarmupHandoffs more
  std::int64_t gap_min_ns = 20'000;   // producer idles between hand-offs
  std::int64_t gap_max_ns = 200'000;
  std::int64_t period_ns = 0;         // > 0: send on a fixed grid t0 + k·period instead (a camera)
  std::int64_t spin_ns = -1;          // Doorbell spin before sleeping; -1: the default
  bool follow_cadence = false;        // the consumer's Doorbell follows the producer's learnt rhythm
};
LatencyStats measure_handoff(Handoff kind, const HandoffOptions& options);

// The producer rhythms every latency benchmark runs:
//   paced     random gaps of 0.5–2 ms, far beyond the consumer's spin: it is
//             asleep in the kernel when the item comes and nothing can tell when;
//   burst     random gaps of 2–40 µs, inside the spin window (sim steps catching
//             up, a stage finishing just before its successor looks again);
//   periodic  one item every 1 ms on a fixed grid, as a camera sends frames
//             (30–120 Hz behave the same per frame; only the share of a core
//             that spinning costs is smaller); with `follow_cadence` the
//             consumer spins across the moment the next item is due.
enum class Pacing { kPaced, kBurst, kPeriodic };
const char* to_string(Pacing p);
HandoffOptions options_for(Pacing p, int samples);

struct ThroughputStats {
  std::uint64_t items = 0;
  double seconds = 0;
  double items_per_s = 0;
  std::uint64_t sleeps = 0;  // times a stage thread found nothing and slept
};
ThroughputStats measure_chain(std::uint64_t items, std::size_t queue_capacity = 1024, std::int64_t spin_ns = -1);

// "N cores, <CPU model>" from the OS.
std::string machine_description();

}  // namespace arfluid::bench
