// Hand-off latency between two stage threads: BoundedFifo, Mailbox and a
// std::mutex + std::deque queue (woken by the same Doorbell, and by a
// condition variable), in the same run. Counters p50_us / p99_us / max_us are
// per hand-off; each iteration is one batch of isolated hand-offs.
//   build/src/runtime/bench/bench_runtime_handoff --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "runtime/bench/handoff.hpp"

namespace {

using arfluid::bench::Handoff;

void BM_Handoff(benchmark::State& state) {
  const auto kind = static_cast<Handoff>(state.range(0));
  arfluid::bench::HandoffOptions o;
  o.samples = static_cast<int>(state.range(1));
  o.spins = static_cast<int>(state.range(2));
  arfluid::bench::LatencyStats s;
  for (auto _ : state) {
    s = arfluid::bench::measure_handoff(kind, o);
    benchmark::DoNotOptimize(s);
  }
  state.SetLabel(arfluid::bench::to_string(kind));
  state.counters["p50_us"] = s.p50_us;
  state.counters["p99_us"] = s.p99_us;
  state.counters["max_us"] = s.max_us;
  state.counters["mean_us"] = s.mean_us;
}

// Args: transport, hand-offs per iteration, Doorbell spins before sleeping.
BENCHMARK(BM_Handoff)
    ->ArgNames({"transport", "n", "spins"})
    ->Args({static_cast<int>(Handoff::kFifo), 5000, 4000})
    ->Args({static_cast<int>(Handoff::kMailbox), 5000, 4000})
    ->Args({static_cast<int>(Handoff::kMutexDeque), 5000, 4000})
    ->Args({static_cast<int>(Handoff::kMutexCondvar), 5000, 4000})
    ->Args({static_cast<int>(Handoff::kFifo), 5000, 0})
    ->Args({static_cast<int>(Handoff::kMailbox), 5000, 0})
    ->Args({static_cast<int>(Handoff::kMutexDeque), 5000, 0})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
