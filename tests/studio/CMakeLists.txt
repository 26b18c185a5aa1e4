find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
set(CMAKE_AUTOMOC ON)
add_executable(tst_mainwindow tst_mainwindow.cpp)
target_link_libraries(tst_mainwindow PRIVATE ls_studio_app Qt6::Test ls_warnings)
target_compile_definitions(tst_mainwindow PRIVATE LS_BINARY_DIR="${PROJECT_BINARY_DIR}"
  LS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME tst_mainwindow COMMAND tst_mainwindow)
# Needs an X display (scripts/check runs ctest under xvfb-run).
set_tests_properties(tst_mainwindow PROPERTIES LABELS studio
  ENVIRONMENT "${LS_GL_TEST_ENVIRONMENT};LS_TEST_TMP=${PROJECT_BINARY_DIR}/test-tmp")

add_executable(tst_document tst_document.cpp)
target_link_libraries(tst_document PRIVATE ls_studio_app Qt6::Test ls_warnings)
target_compile_definitions(tst_document PRIVATE LS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME tst_document COMMAND tst_document)
set_tests_properties(tst_document PROPERTIES LABELS studio
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen;LS_TEST_TMP=${PROJECT_BINARY_DIR}/test-tmp")
