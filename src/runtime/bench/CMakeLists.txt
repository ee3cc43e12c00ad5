# runtime benchmarks (Google Benchmark): hand-off latency and chain throughput.
arfluid_add_benchmark(NAME bench_runtime_handoff SOURCES bench_handoff.cpp LIBS arfluid_runtime_bench)
arfluid_add_benchmark(NAME bench_runtime_chain SOURCES bench_chain.cpp LIBS arfluid_runtime_bench)
