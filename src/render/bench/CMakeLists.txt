# render benchmarks (Google Benchmark).
