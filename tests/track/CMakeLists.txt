# Speaker tracking. The real-pixel tests need python3-skimage (the astronaut photo) and
# libdlib-data (the shape predictor); they skip with a message when either is missing.
ls_add_gtest(tst_motionfitter
  SOURCES tst_motionfitter.cpp
  LIBS ls_track
  LABEL track)
ls_add_gtest(tst_temporalfilter
  SOURCES tst_temporalfilter.cpp
  LIBS ls_track
  LABEL track)
ls_add_gtest(tst_speakertracker
  SOURCES tst_speakertracker.cpp warpedvideo.cpp
  LIBS ls_track
  LABEL track)

# The proxy-head round trip renders offscreen with VTK (needs an X display, so it is labelled
# "render" and runs under Xvfb with the render tests; it skips without DISPLAY).
add_executable(tst_proxyroundtrip tst_proxyroundtrip.cpp)
target_link_libraries(tst_proxyroundtrip PRIVATE ls_track ls_render GTest::gtest GTest::gtest_main ls_warnings)
target_compile_definitions(tst_proxyroundtrip PRIVATE
  LS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LS_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(tst_proxyroundtrip DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS render TIMEOUT 600
  ENVIRONMENT "${LS_GL_GTEST_ENVIRONMENT}")
