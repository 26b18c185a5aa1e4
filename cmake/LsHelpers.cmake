# ls_add_core_library(<name> SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# One static library per core layer, named ls_<name>, include root = repository root so that
# headers are included as "core/<layer>/<file>.h".
function(ls_add_core_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(ls_${name} STATIC ${ARG_SOURCES})
  target_include_directories(ls_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(ls_${name} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ls_warnings ${ARG_PRIVATE_LIBS})
  set_target_properties(ls_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# ls_add_gtest(<name> SOURCES ... LIBS ... LABEL <layer> [SERIAL])
# A GoogleTest executable registered with ctest (one ctest entry per test case). Tests find
# their fixtures through LS_SOURCE_DIR / LS_BINARY_DIR definitions. SERIAL: its cases run alone
# (they start processes of their own, or time things).
function(ls_add_gtest name)
  cmake_parse_arguments(ARG "SERIAL" "LABEL" "SOURCES;LIBS" ${ARGN})
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main ls_warnings
                                        ls_test_scratch)
  target_compile_definitions(${name} PRIVATE
    LS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "${ARG_LABEL}" ENVIRONMENT "LS_TEST_TMP=${PROJECT_BINARY_DIR}/test-tmp"
               RUN_SERIAL ${serial})
endfunction()
