ls_add_gtest(tst_eval SOURCES tst_eval.cpp LIBS ls_eval ls_synth LABEL eval)
ls_add_gtest(tst_cueresponse SOURCES tst_cueresponse.cpp LIBS ls_eval ls_synth LABEL eval)
