ls_add_gtest(tst_tokentrack SOURCES tst_tokentrack.cpp LIBS ls_types LABEL types)
