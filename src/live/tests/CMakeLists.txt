arfluid_add_test(NAME live_tool_motion_test SOURCES test_tool_motion.cpp
  LIBS arfluid_live LABELS "live" TIMEOUT 60)
# The headless output's writer thread; the ThreadSanitizer stage of scripts/test.sh runs it too.
arfluid_add_test(NAME live_headless_output_test SOURCES test_headless_output.cpp sanitizer_suppressions.cpp
  LIBS arfluid_live LABELS "live;sanitize" TIMEOUT 60)
# End to end on the synthetic camera: lavapipe (or any Vulkan device), CPU simulation, offscreen.
arfluid_add_test(NAME live_pipeline_test SOURCES test_live_pipeline.cpp sanitizer_suppressions.cpp
  LIBS arfluid_live arfluid_scene LABELS "live" TIMEOUT 600)
# A short stress run; the ThreadSanitizer stage of scripts/test.sh runs it too (label sanitize).
arfluid_add_test(NAME live_stress_test SOURCES test_stress.cpp sanitizer_suppressions.cpp
  LIBS arfluid_live arfluid_scene LABELS "live;sanitize" TIMEOUT 600)
foreach(t live_pipeline_test live_stress_test)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE ARFLUID_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endforeach()
