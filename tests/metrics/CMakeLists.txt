ls_add_gtest(tst_metrics SOURCES tst_synchrony.cpp tst_frechet.cpp tst_sequencemetrics.cpp LIBS ls_metrics LABEL metrics)
