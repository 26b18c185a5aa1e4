# The codebook inspector on a tiny bundle trained in the test (no torch here: the torch-free
# API of core/model only).
ls_add_gtest(tst_inspect SOURCES tst_inspect.cpp LIBS ls_inspect ls_model ls_face LABEL inspect)
