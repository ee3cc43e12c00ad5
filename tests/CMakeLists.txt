# tests: end-to-end tests of the `arfluid` executable (the command-line contract).
# Each stage's own unit tests live beside its code in src/<stage>/tests.
if(NOT ARFLUID_TESTS)
  return()
endif()
add_test(NAME cli_contract COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_contract.sh $<TARGET_FILE:arfluid>)
set_tests_properties(cli_contract PROPERTIES TIMEOUT 300 LABELS "cli")
add_test(NAME cli_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh $<TARGET_FILE:arfluid>)
set_tests_properties(cli_bad_input PROPERTIES TIMEOUT 300 LABELS "cli")

# The live demo in a window: under a private Xvfb (with_xvfb.sh) on whatever
# Vulkan device presents there (lavapipe in CI). It must open the window (not
# fall back to headless), run in real time for 2 s, render frames and stop cleanly.
find_program(ARFLUID_XVFB Xvfb)
if(ARFLUID_XVFB)
  add_test(NAME cli_run_window COMMAND bash ${PROJECT_SOURCE_DIR}/src/render/tests/with_xvfb.sh
    bash -c "out=$('$<TARGET_FILE:arfluid>' demo --duration 2 --width 640 --height 480 2>&1); rc=$?; echo \"$out\"; test $rc -eq 0 && grep -q -- '-> window; real time' <<<\"$out\" && grep -qE 'rendered [1-9][0-9]; dropped' <<<\"$out\"")
  set_tests_properties(cli_run_window PROPERTIES TIMEOUT 120 LABELS "cli")
endif()
