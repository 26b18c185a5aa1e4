find_package(GTest REQUIRED)
include(GoogleTest)

# Linked into every ls_add_gtest executable: a passing test process removes its scratch folders.
add_library(ls_test_scratch OBJECT scratchcleanup.cpp)
target_include_directories(ls_test_scratch PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ls_test_scratch PRIVATE GTest::gtest ls_warnings)

# The environment of tests that open an offscreen GL context (VTK, under Xvfb). LeakSanitizer
# is off for them in the sanitizer builds: Mesa's driver is unloaded at exit and the blocks its
# globals held are then reported as leaked (none are with the driver kept loaded).
set(LS_GL_TEST_ENVIRONMENT "QT_QPA_PLATFORM=xcb;QT_XCB_GL_INTEGRATION=xcb_glx;ASAN_OPTIONS=detect_leaks=0")
# gtest_discover_tests(... PROPERTIES ENVIRONMENT) keeps only the first entry of a list (CMake
# 3.25 flattens it), so discovered GL tests get the leak setting alone: the display variables
# come from ./scripts/check, which exports them, and their scratch folders from testutil.h's
# fallback (the system's temp folder).
set(LS_GL_GTEST_ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

add_subdirectory(base)
add_subdirectory(types)
add_subdirectory(plot)
add_subdirectory(motion)
add_subdirectory(audio)
add_subdirectory(synth)
add_subdirectory(metrics)
add_subdirectory(face)
add_subdirectory(interchange)
add_subdirectory(media)
add_subdirectory(render)
add_subdirectory(model)
add_subdirectory(eval)
add_subdirectory(track)
add_subdirectory(inspect)
add_subdirectory(session)
add_subdirectory(cli)
if(LS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(LS_BUILD_STUDIO)
  add_subdirectory(studio)
  add_subdirectory(widgets)
  add_subdirectory(mesh)
endif()
