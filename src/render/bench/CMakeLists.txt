# render benchmarks (Google Benchmark): see profiling/render.md.
arfluid_add_benchmark(NAME render_bench SOURCES render_bench.cpp LIBS arfluid_render)
