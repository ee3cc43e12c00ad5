arfluid_add_test(NAME live_tool_motion_test SOURCES test_tool_motion.cpp
  LIBS arfluid_live LABELS "live" TIMEOUT 60)
# End to end on the synthetic camera: lavapipe (or any Vulkan device), CPU simulation, offscreen.
arfluid_add_test(NAME live_pipeline_test SOURCES test_live_pipeline.cpp
  LIBS arfluid_live arfluid_scene LABELS "live" TIMEOUT 600)
if(TARGET live_pipeline_test)
  target_compile_definitions(live_pipeline_test PRIVATE ARFLUID_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
