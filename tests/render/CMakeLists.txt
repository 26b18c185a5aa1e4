# Render tests need an X display (VTK offscreen uses GLX): ctest runs them under Xvfb, with the
# environment the studio tests use, labelled "render".
add_executable(tst_render tst_facerenderer.cpp tst_performancevideo.cpp)
target_link_libraries(tst_render PRIVATE ls_render ls_plot ls_face GTest::gtest GTest::gtest_main ls_warnings)
target_compile_definitions(tst_render PRIVATE
  LS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LS_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(tst_render DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS render
  ENVIRONMENT "${LS_GL_GTEST_ENVIRONMENT}")

# Regenerates the committed images: tests/render/baselines/face-*.png (256x256) and
# docs/images/face-*.png (512x512), and prints the render speed:
#   xvfb-run -a build/tests/render/face_render_tool <repository root>
add_executable(face_render_tool face_render_tool.cpp)
target_link_libraries(face_render_tool PRIVATE ls_render ls_plot ls_face ls_warnings)
