ls_add_gtest(tst_session SOURCES tst_session.cpp LIBS ls_session LABEL session)
# The writer tst_crashsafe kills mid-save.
add_executable(crashsave_child crashsave_child.cpp)
target_link_libraries(crashsave_child PRIVATE ls_session ls_warnings)
ls_add_gtest(tst_crashsafe SOURCES tst_crashsafe.cpp LIBS ls_base LABEL session)
target_compile_definitions(tst_crashsafe PRIVATE LS_CRASHSAVE_CHILD="$<TARGET_FILE:crashsave_child>")
add_dependencies(tst_crashsafe crashsave_child)
