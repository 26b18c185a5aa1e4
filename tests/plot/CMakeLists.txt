ls_add_gtest(tst_plot SOURCES tst_plot.cpp LIBS ls_plot LABEL plot)
