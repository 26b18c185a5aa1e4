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
# With a trained bundle, resampling is measured on speech too (a synthetic conversation).
add_test(NAME cli_bench_resamples_on_speech
  COMMAND listener-cli bench --quick --config ${PROJECT_SOURCE_DIR}/models/configs/listening-concat.json
          --model ${PROJECT_SOURCE_DIR}/models/configs/listening-concat.json=${PROJECT_SOURCE_DIR}/models/studio.lsm)
set_tests_properties(cli_bench_resamples_on_speech PROPERTIES LABELS cli TIMEOUT 300
  PASS_REGULAR_EXPRESSION "on speech: a synthetic conversation \\(synth seed 1, 180 s\\):\n +resample one window \\+ redecode, p50 +[0-9.]+ ms[^\n]*\n[^\n]*\n[^\n]*\n +time per resample, mean +[0-9.]+ ms: steps [0-9.]+, decoding [0-9.]+")
# A config whose past is longer than a span's tokens (past_tokens 8) is measured too.
add_test(NAME cli_bench_a_longer_past
  COMMAND listener-cli bench --quick --config ${CMAKE_CURRENT_SOURCE_DIR}/configs/past-tokens-8.json)
set_tests_properties(cli_bench_a_longer_past PROPERTIES LABELS cli TIMEOUT 300
  PASS_REGULAR_EXPRESSION "decode \\+ re-encode \\+ predict step +[0-9.]+ ms")
# A bundle of another config is refused, naming the difference (the default model has 256 codes).
add_test(NAME cli_bench_refuses_a_bundle_of_another_config
  COMMAND listener-cli bench --quick --config studio
          --model studio=${PROJECT_SOURCE_DIR}/models/studio.lsm)
set_tests_properties(cli_bench_refuses_a_bundle_of_another_config PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "studio.lsm was trained with config '[^']+', whose model is not that of 'studio' \\(vq.codebook_size: 128 in the config, 256 in the bundle\\)")

# listener-cli render needs an X display for the offscreen VTK renderer (run under xvfb-run).
add_test(NAME cli_render
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:listener-cli> -DWORK=${PROJECT_BINARY_DIR}/test-tmp/cli-render
          -P ${CMAKE_CURRENT_SOURCE_DIR}/render.cmake)
set_tests_properties(cli_render PROPERTIES LABELS render TIMEOUT 300
  ENVIRONMENT "${LS_GL_TEST_ENVIRONMENT}")

add_test(NAME cli_eval
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:listener-cli> -DMODEL=${PROJECT_SOURCE_DIR}/models/studio.lsm
          -DWORK=${PROJECT_BINARY_DIR}/test-tmp/cli-eval -P ${CMAKE_CURRENT_SOURCE_DIR}/eval.cmake)
set_tests_properties(cli_eval PROPERTIES LABELS cli TIMEOUT 600)

# listener-cli inspect renders a contact sheet (X display: run under xvfb-run).
add_test(NAME cli_inspect
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:listener-cli> -DMODEL=${PROJECT_SOURCE_DIR}/models/studio.lsm
          -DWORK=${PROJECT_BINARY_DIR}/test-tmp/cli-inspect -P ${CMAKE_CURRENT_SOURCE_DIR}/inspect.cmake)
set_tests_properties(cli_inspect PROPERTIES LABELS render TIMEOUT 600
  ENVIRONMENT "${LS_GL_TEST_ENVIRONMENT}")

# The shipped recipe, shortened, learns the planted response lag of its corpus (issue 16, "Any
# planted policy"): two trainings of ~2.5 min each on one thread, separate entries so that they
# run side by side (and first: the highest COST), then the comparison.
foreach(lag 10 26)
  add_test(NAME recipe_trains_on_the_planted_lag_${lag}
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:listener-cli>
            -DRECIPE=${PROJECT_SOURCE_DIR}/models/configs/listening-concat.json
            -DWORK=${PROJECT_BINARY_DIR}/test-tmp/recipe-lags -DLAG=${lag}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/recipe_lags.cmake)
  set_tests_properties(recipe_trains_on_the_planted_lag_${lag} PROPERTIES LABELS "cli;recipe"
    TIMEOUT 1500 COST 100000 FIXTURES_SETUP recipe_lag_${lag} ENVIRONMENT OMP_NUM_THREADS=1)
endforeach()
add_test(NAME recipe_follows_the_planted_lag
  COMMAND ${CMAKE_COMMAND} -DWORK=${PROJECT_BINARY_DIR}/test-tmp/recipe-lags "-DCOMPARE=10;26"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/recipe_lags.cmake)
set_tests_properties(recipe_follows_the_planted_lag PROPERTIES LABELS "cli;recipe"
  FIXTURES_REQUIRED "recipe_lag_10;recipe_lag_26")

# Recorded speech: held-out espeak-ng voices in rooms (scripts/make-speech) are answered by the
# shipped model, and synth --recordings mixes recordings into a corpus (needs espeak-ng, sox).
add_test(NAME cli_recorded_speech
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:listener-cli> -DMODEL=${PROJECT_SOURCE_DIR}/models/studio.lsm
          -DSCRIPT=${PROJECT_SOURCE_DIR}/scripts/make-speech
          -DWORK=${PROJECT_BINARY_DIR}/test-tmp/cli-speech -P ${CMAKE_CURRENT_SOURCE_DIR}/speech.cmake)
set_tests_properties(cli_recorded_speech PROPERTIES LABELS cli TIMEOUT 600)

# The catalogue of malformed inputs: one ctest entry per case (issue 17).
ls_add_gtest(tst_malformed SOURCES tst_malformed.cpp LIBS ls_motion ls_audio ls_base LABEL cli)
target_compile_definitions(tst_malformed PRIVATE LS_CLI="$<TARGET_FILE:listener-cli>")
add_dependencies(tst_malformed listener-cli)

# Data-parallel training over c10d/Gloo on the loopback interface (issue 19): ranks agree bit
# for bit and follow one process, a dead rank or a missing master is named, checkpoints resume
# with another world size. The cases start several processes each, so they run alone.
ls_add_gtest(tst_distributed SOURCES tst_distributed.cpp LIBS ls_base LABEL cli SERIAL)
target_compile_definitions(tst_distributed PRIVATE LS_CLI="$<TARGET_FILE:listener-cli>")
add_dependencies(tst_distributed listener-cli)

add_test(NAME cli_export
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:listener-cli> -DWORK=${PROJECT_BINARY_DIR}/test-tmp/cli-export
          -DVALIDATOR=${PROJECT_SOURCE_DIR}/tests/tools/gltf-validator
          -DMODEL=${PROJECT_SOURCE_DIR}/models/studio.lsm -DDEMO=${PROJECT_SOURCE_DIR}/resources/demo
          -P ${CMAKE_CURRENT_SOURCE_DIR}/export.cmake)
set_tests_properties(cli_export PROPERTIES LABELS cli TIMEOUT 300)
