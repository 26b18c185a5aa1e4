# MeshView (widgets/mesh) tests and its paint-rate bench; they need an X display
# (scripts/check runs ctest under xvfb-run).
find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
set(CMAKE_AUTOMOC ON)

add_library(ls_mesh_testutil INTERFACE)
target_link_libraries(ls_mesh_testutil INTERFACE ls_widgets_mesh)
if(TARGET ls_face)
  target_link_libraries(ls_mesh_testutil INTERFACE ls_face)
  target_compile_definitions(ls_mesh_testutil INTERFACE LS_HAVE_PROXYHEAD)
endif()

add_executable(tst_meshview tst_meshview.cpp meshtestutil.h)
target_link_libraries(tst_meshview PRIVATE ls_mesh_testutil Qt6::Test ls_warnings)
target_compile_definitions(tst_meshview PRIVATE LS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME tst_meshview COMMAND tst_meshview)
set_tests_properties(tst_meshview PROPERTIES LABELS studio TIMEOUT 120
  ENVIRONMENT "${LS_GL_TEST_ENVIRONMENT};LS_TEST_TMP=${PROJECT_BINARY_DIR}/test-tmp")

# Speed figures only (not a ctest): xvfb-run -a build/tests/mesh/bench_meshview
add_executable(bench_meshview bench_meshview.cpp meshtestutil.h)
target_link_libraries(bench_meshview PRIVATE ls_mesh_testutil ls_warnings)
