arfluid_add_test(NAME live_tool_motion_test SOURCES test_tool_motion.cpp
  LIBS arfluid_live LABELS "live" TIMEOUT 60)
