# runtime: what joins the stages — time, stamped values, poses, queues,
# mailboxes, stage threads, the fixed-rate loop and per-frame tracing.
add_library(arfluid_runtime STATIC
  stage.cpp
  trace.cpp
  demo/synthetic_pipeline.cpp
  bench/handoff.cpp
)
target_include_directories(arfluid_runtime PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_runtime PUBLIC Eigen3::Eigen moodycamel Threads::Threads)

add_subdirectory(tests)
add_subdirectory(bench)
