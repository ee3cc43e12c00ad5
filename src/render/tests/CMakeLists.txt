arfluid_add_test(NAME render_projection_test SOURCES projection_test.cpp LIBS arfluid_render LABELS render TIMEOUT 60)
arfluid_add_test(NAME render_renderer_test SOURCES renderer_test.cpp LIBS arfluid_render LABELS render TIMEOUT 180)
arfluid_add_test(NAME render_frame_writer_test SOURCES frame_writer_test.cpp LIBS arfluid_render LABELS render TIMEOUT 60)
arfluid_add_test(NAME render_soak_test SOURCES soak_test.cpp LIBS arfluid_render LABELS render TIMEOUT 180)
# The soak test checks lavapipe's per-frame memory too: it runs on lavapipe even
# where a GPU would be picked first (the Vulkan loader sees only that driver).
file(GLOB _lavapipe_icd /usr/share/vulkan/icd.d/lvp_icd*.json)
# It measures the process's resident memory over 1 000 frames: lavapipe's
# scratch memory grows with how its threads get scheduled, and beside another
# test that loads both cores (the live pipeline's) it grew 2 MB where alone it
# stays under the 1 MB bound, so it runs alone.
if(TARGET render_soak_test)
  set_tests_properties(render_soak_test PROPERTIES RUN_SERIAL TRUE)
endif()
if(_lavapipe_icd AND TARGET render_soak_test)
  list(GET _lavapipe_icd 0 _lavapipe_icd)
  set_property(TEST render_soak_test APPEND PROPERTY ENVIRONMENT
    "VK_ICD_FILENAMES=${_lavapipe_icd}" "VK_DRIVER_FILES=${_lavapipe_icd}")
endif()
arfluid_add_test(NAME render_reference_test SOURCES reference_test.cpp LIBS arfluid_render LABELS render TIMEOUT 120)

# Window mode needs an X server: ctest starts a private Xvfb through
# with_xvfb.sh (CI installs xvfb; scripts/setup.sh lists it). Without Xvfb the test runs
# as is and fails when there is no display, rather than being skipped.
if(ARFLUID_TESTS)
  add_executable(render_window_test window_test.cpp)
  target_link_libraries(render_window_test PRIVATE arfluid_render GTest::gtest GTest::gtest_main)
  find_program(ARFLUID_XVFB Xvfb)
  if(ARFLUID_XVFB)
    set(_window_cmd bash ${CMAKE_CURRENT_SOURCE_DIR}/with_xvfb.sh $<TARGET_FILE:render_window_test>)
  else()
    set(_window_cmd $<TARGET_FILE:render_window_test>)
  endif()
  add_test(NAME render_window_test COMMAND ${_window_cmd})
  set_tests_properties(render_window_test PROPERTIES TIMEOUT 120 LABELS render
    ENVIRONMENT "ARFLUID_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
