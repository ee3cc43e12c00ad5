// Hand-off latency between two stage threads: BoundedFifo, Mailbox and a
// std::mutex + std::deque queue (woken by the same Doorbell, and by a
// condition variable), in the same run. Counters p50_us / p99_us / max_us are
// per hand-off; one iteration is a batch of isolated hand-offs, each after the
// producer idled a random gap:
//   paced  gaps of 0.5-2 ms, far beyond the consumer's spin: it is asleep in
//          the kernel when the item comes (a camera frame's case);
//   burst  gaps of 2-40 us, inside the spin window (sim steps catching up,
//          a stage finishing just before its successor looks again).
//   build/src/runtime/bench/bench_runtime_handoff --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "runtime/bench/handoff.hpp"

namespace {

using arfluid::bench::Handoff;

void BM_Handoff(benchmark::State& state) {
  const auto kind = static_cast<Handoff>(state.range(0));
  const bool paced = state.range(1) != 0;
  arfluid::bench::HandoffOptions o;
  o.samples = paced ? 2000 : 10000;
  o.gap_min_ns = paced ? 500'000 : 2'000;
  o.gap_max_ns = paced ? 2'000'000 : 40'000;
  o.spin_ns = state.range(2) * 1000;
  arfluid::bench::LatencyStats s;
  for (auto _ : state) {
    s = arfluid::bench::measure_handoff(kind, o);
    benchmark::DoNotOptimize(s);
  }
  state.SetLabel(std::string(arfluid::bench::to_string(kind)) + (paced ? " paced" : " burst"));
  state.counters["p50_us"] = s.p50_us;
  state.counters["p99_us"] = s.p99_us;
  state.counters["max_us"] = s.max_us;
  state.counters["mean_us"] = s.mean_us;
}

void Transports(benchmark::internal::Benchmark* b) {
  for (int paced : {1, 0}) {
    for (int kind : {0, 1, 2, 3}) b->Args({kind, paced, 50});
  }
  // The same without the spin phase: every hand-off goes through the kernel.
  for (int kind : {0, 1, 2}) b->Args({kind, 0, 0});
}

BENCHMARK(BM_Handoff)
    ->ArgNames({"transport", "paced", "spin_us"})
    ->Apply(Transports)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
