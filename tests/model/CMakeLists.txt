find_package(Torch REQUIRED)
# The token rule is torch-free; its test compiles without torch's headers.
ls_add_gtest(tst_tokenpick SOURCES tst_tokenpick.cpp LIBS ls_model LABEL model)
# These tests reach into core/model/nn and so link torch themselves.
ls_add_gtest(tst_modules SOURCES tst_modules.cpp LIBS ls_model torch LABEL model)
ls_add_gtest(tst_model SOURCES tst_bundle.cpp tst_generator.cpp tst_training.cpp LIBS ls_model torch LABEL model)
