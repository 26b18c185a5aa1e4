find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
set(CMAKE_AUTOMOC ON)

# One QtTest executable per widget; they need an X display (scripts/check runs ctest under
# xvfb-run), hence the xcb environment and the "studio" label.
function(ls_add_widget_test name)
  add_executable(${name} ${name}.cpp widgettestutil.h)
  target_link_libraries(${name} PRIVATE ls_widgets Qt6::Test ls_warnings)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS studio
    ENVIRONMENT "${LS_GL_TEST_ENVIRONMENT};LS_TEST_TMP=${PROJECT_BINARY_DIR}/test-tmp")
endfunction()

ls_add_widget_test(tst_timeaxis)
ls_add_widget_test(tst_codepalette)
ls_add_widget_test(tst_waveformview)
ls_add_widget_test(tst_tokentimeline)
ls_add_widget_test(tst_probabilityheatmap)
ls_add_widget_test(tst_timelinepanel)
ls_add_widget_test(tst_videoview)
ls_add_widget_test(tst_synchronyplots)
ls_add_widget_test(tst_transportbar)
ls_add_widget_test(tst_codebookdock)

# The gallery behind docs/images/widget-*.png, also run as a smoke test (into the build tree).
# It compiles the studio's style file (Qt only) rather than linking the whole studio app.
add_executable(widget-gallery widget_gallery.cpp ${PROJECT_SOURCE_DIR}/app/studio/studiostyle.cpp)
target_link_libraries(widget-gallery PRIVATE ls_widgets ls_synth ls_warnings)
add_test(NAME widget_gallery COMMAND widget-gallery ${PROJECT_BINARY_DIR}/widget-gallery)
set_tests_properties(widget_gallery PROPERTIES LABELS studio
  ENVIRONMENT "${LS_GL_TEST_ENVIRONMENT}")

# The Codebook dock and heatmap screenshots (docs/images/codebook-dock.png, heatmap.png) from
# models/studio.lsm: xvfb-run -a build/tests/widgets/codebook-gallery docs/images
add_executable(codebook-gallery codebook_gallery.cpp ${PROJECT_SOURCE_DIR}/app/studio/studiostyle.cpp)
target_link_libraries(codebook-gallery PRIVATE ls_widgets ls_inspect ls_render ls_synth ls_warnings)
target_compile_definitions(codebook-gallery PRIVATE LS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
