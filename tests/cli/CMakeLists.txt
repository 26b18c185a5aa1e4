# End-to-end checks of listener-cli as a user meets it.
add_test(NAME cli_synth_info
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:listener-cli> -DWORK=${PROJECT_BINARY_DIR}/test-tmp/cli
          -P ${CMAKE_CURRENT_SOURCE_DIR}/synth_info.cmake)
set_tests_properties(cli_synth_info PROPERTIES LABELS cli TIMEOUT 300)

add_test(NAME cli_generate
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:listener-cli> -DMODEL=${PROJECT_SOURCE_DIR}/models/studio.lsm
          -DWORK=${PROJECT_BINARY_DIR}/test-tmp/cli-generate -P ${CMAKE_CURRENT_SOURCE_DIR}/generate.cmake)
set_tests_properties(cli_generate PROPERTIES LABELS cli TIMEOUT 300)

add_test(NAME cli_bench_quick COMMAND listener-cli bench --quick --config studio)
set_tests_properties(cli_bench_quick PROPERTIES LABELS cli TIMEOUT 300
  PASS_REGULAR_EXPRESSION "resample one window")
