// Throughput of a four-stage chain of empty stages (source, two relays, sink)
// joined by BoundedFifos: items per second delivered end to end.
//   build/src/runtime/bench/bench_runtime_chain --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "runtime/bench/handoff.hpp"

namespace {

void BM_Chain4(benchmark::State& state) {
  const auto items = static_cast<std::uint64_t>(state.range(0));
  const auto capacity = static_cast<std::size_t>(state.range(1));
  arfluid::bench::ThroughputStats s;
  for (auto _ : state) {
    s = arfluid::bench::measure_chain(items, capacity);
    state.SetIterationTime(s.seconds);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * items));
  state.counters["Mitems_per_s"] = s.items_per_s * 1e-6;
  state.counters["sleeps"] = static_cast<double>(s.sleeps);
}

BENCHMARK(BM_Chain4)
    ->ArgNames({"items", "capacity"})
    ->Args({2'000'000, 1024})
    ->Args({2'000'000, 64})
    ->Iterations(3)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
