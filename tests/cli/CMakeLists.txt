# End-to-end checks of listener-cli as a user meets it.
add_test(NAME cli_synth_info
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:listener-cli> -DWORK=${PROJECT_BINARY_DIR}/test-tmp/cli
          -P ${CMAKE_CURRENT_SOURCE_DIR}/synth_info.cmake)
set_tests_properties(cli_synth_info PROPERTIES LABELS cli TIMEOUT 300)
