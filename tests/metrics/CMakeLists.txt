ls_add_gtest(tst_metrics SOURCES tst_synchrony.cpp LIBS ls_metrics LABEL metrics)
