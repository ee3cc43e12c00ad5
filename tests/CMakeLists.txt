# tests: end-to-end tests of the `arfluid` executable (the command-line contract).
# Each stage's own unit tests live beside its code in src/<stage>/tests.
if(NOT ARFLUID_TESTS)
  return()
endif()
add_test(NAME cli_contract COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_contract.sh $<TARGET_FILE:arfluid>)
set_tests_properties(cli_contract PROPERTIES TIMEOUT 300 LABELS "cli")
