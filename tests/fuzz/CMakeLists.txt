# libFuzzer targets need clang; the main build may use GCC, so they are an external sub-build
# with clang++ over the same sources. ctest runs each fuzzer for a bounded time.
find_program(LS_CLANGXX NAMES clang++ clang++-14)
if(NOT LS_CLANGXX)
  message(STATUS "clang++ not found: fuzz targets disabled")
  return()
endif()
include(ExternalProject)
set(LS_FUZZ_BIN ${CMAKE_CURRENT_BINARY_DIR}/fuzzers-build)
ExternalProject_Add(ls_fuzzers
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/project
  BINARY_DIR ${LS_FUZZ_BIN}
  CMAKE_ARGS -DCMAKE_CXX_COMPILER=${LS_CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
             -DLS_SOURCE_DIR=${PROJECT_SOURCE_DIR} -G Ninja
  BUILD_ALWAYS ON
  INSTALL_COMMAND "")

set(LS_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzzer runs under ctest")
# target:seed folder under seeds/ (committed; tests/fuzz/README.md says how each was made).
foreach(pair fuzz_npy:npy fuzz_npz:npy fuzz_flame_json:flame_json fuzz_project:project
             fuzz_wav:wav fuzz_synth_config:synth_config fuzz_model_config:model_config
             fuzz_bundle:bundle)
  string(REPLACE ":" ";" parts ${pair})
  list(GET parts 0 target)
  list(GET parts 1 seeds)
  # libFuzzer writes new inputs into its first corpus folder: a scratch one in the build tree;
  # the committed seeds are only read.
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus-${target})
  add_test(NAME ${target}
    COMMAND sh -c "mkdir -p '${corpus}' && exec '${LS_FUZZ_BIN}/${target}' -max_total_time=${LS_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 '${corpus}' '${CMAKE_CURRENT_SOURCE_DIR}/seeds/${seeds}'")
  set_tests_properties(${target} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
