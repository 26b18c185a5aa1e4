ls_add_gtest(tst_synth SOURCES tst_synth.cpp tst_speechanalysis.cpp LIBS ls_synth ls_metrics LABEL synth)
