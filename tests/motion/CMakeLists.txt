ls_add_gtest(tst_motion SOURCES tst_motionsequence.cpp tst_flamejson.cpp tst_l2ldataset.cpp tst_adjustment.cpp LIBS ls_motion LABEL motion)
