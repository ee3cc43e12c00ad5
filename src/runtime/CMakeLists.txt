# runtime: what joins the stages — time, stamped values, poses, queues,
# mailboxes, stage threads, the fixed-rate loop and per-frame tracing.
add_library(arfluid_runtime STATIC
  atomic_file.cpp
  input_file.cpp
  stage.cpp
  trace.cpp
)
target_include_directories(arfluid_runtime PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_runtime PUBLIC Eigen3::Eigen moodycamel Threads::Threads)

# Measurement code, kept out of the production library: hand-off latency and
# the empty-stage pipeline (four stage threads doing stand-in work), used by
# the benchmarks, `arfluid bench runtime|pipeline` and the runtime's tests.
add_library(arfluid_runtime_bench STATIC
  bench/handoff.cpp
  bench/synthetic_pipeline.cpp
)
target_link_libraries(arfluid_runtime_bench PUBLIC arfluid_runtime)

add_subdirectory(tests)
add_subdirectory(bench)
