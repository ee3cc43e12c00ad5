// Hand-off latency between two stage threads: BoundedFifo, Mailbox and a
// std::mutex + std::deque queue (woken by the same Doorbell, and by a
// condition variable), and the floor under a sleeping consumer (a futex word,
// no queue), in the same run. Counters p50_us / p99_us / max_us are
// per hand-off, woken_pct the share that had to wake a sleeping consumer; one iteration is a batch of isolated hand-offs, the producer
// idling between them by one of the rhythms of handoff.hpp (paced, burst,
// periodic).
//   build/src/runtime/bench/bench_runtime_handoff --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "runtime/bench/handoff.hpp"
#include "runtime/doorbell.hpp"

namespace {

using arfluid::bench::Handoff;

using arfluid::bench::Pacing;

void BM_Handoff(benchmark::State& state) {
  const auto kind = static_cast<Handoff>(state.range(0));
  const auto pacing = static_cast<Pacing>(state.range(1));
  arfluid::bench::HandoffOptions o =
      arfluid::bench::options_for(pacing, pacing == Pacing::kBurst ? 10000 : 2000);
  o.spin_ns = state.range(2) * 1000;
  o.follow_cadence = state.range(3) != 0;
  arfluid::bench::LatencyStats s;
  for (auto _ : state) {
    s = arfluid::bench::measure_handoff(kind, o);
    benchmark::DoNotOptimize(s);
  }
  state.SetLabel(std::string(arfluid::bench::to_string(kind)) + " " + arfluid::bench::to_string(pacing) +
                 (o.follow_cadence ? " +cadence" : ""));
  state.counters["p50_us"] = s.p50_us;
  state.counters["p99_us"] = s.p99_us;
  state.counters["max_us"] = s.max_us;
  state.counters["mean_us"] = s.mean_us;
  if (s.woken_pct >= 0) state.counters["woken_pct"] = s.woken_pct;
}

void Transports(benchmark::internal::Benchmark* b) {
  for (Pacing p : {Pacing::kPaced, Pacing::kBurst, Pacing::kPeriodic}) {
    for (int kind : {0, 1, 2, 3, 4}) b->Args({kind, static_cast<int>(p), arfluid::Doorbell::kDefaultSpinNs / 1000, 0});
  }
  // Periodic with the consumer following the producer's cadence.
  for (int kind : {0, 1}) b->Args({kind, static_cast<int>(Pacing::kPeriodic), arfluid::Doorbell::kDefaultSpinNs / 1000, 1});
  // The same without the spin phase: every hand-off goes through the kernel.
  for (int kind : {0, 1, 2}) b->Args({kind, static_cast<int>(Pacing::kBurst), 0, 0});
}

BENCHMARK(BM_Handoff)
    ->ArgNames({"transport", "pacing", "spin_us", "cadence"})
    ->Apply(Transports)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
