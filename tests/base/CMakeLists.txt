ls_add_gtest(tst_npy SOURCES tst_npy.cpp LIBS ls_base LABEL base)
ls_add_gtest(tst_base SOURCES tst_base.cpp LIBS ls_base LABEL base)
