# runtime tests. The concurrency ones carry the `sanitize` label: the TSan and
# ASan+UBSan builds run them too (sized down there with ARFLUID_TSAN/ASAN).
arfluid_add_test(NAME runtime_bounded_fifo_test SOURCES test_bounded_fifo.cpp tsan_suppressions.cpp
  LIBS arfluid_runtime LABELS runtime sanitize TIMEOUT 300)
arfluid_add_test(NAME runtime_mailbox_test SOURCES test_mailbox.cpp tsan_suppressions.cpp
  LIBS arfluid_runtime LABELS runtime sanitize TIMEOUT 300)
arfluid_add_test(NAME runtime_stage_chain_test SOURCES test_stage_chain.cpp tsan_suppressions.cpp
  LIBS arfluid_runtime LABELS runtime sanitize TIMEOUT 600)
arfluid_add_test(NAME runtime_fixed_rate_loop_test SOURCES test_fixed_rate_loop.cpp tsan_suppressions.cpp
  LIBS arfluid_runtime LABELS runtime sanitize TIMEOUT 300)
arfluid_add_test(NAME runtime_basics_test SOURCES test_latency_histogram.cpp test_buffer_pool.cpp test_synthetic_pipeline.cpp test_doorbell.cpp test_atomic_file.cpp tsan_suppressions.cpp
  LIBS arfluid_runtime_bench LABELS runtime sanitize TIMEOUT 300)
# The trace's JSON is checked with nlohmann_json, which only full builds find.
if(TARGET nlohmann_json::nlohmann_json)
  arfluid_add_test(NAME runtime_trace_test SOURCES test_trace.cpp tsan_suppressions.cpp
    LIBS arfluid_runtime nlohmann_json::nlohmann_json LABELS runtime sanitize TIMEOUT 300)
endif()
