find_package(Torch REQUIRED)
# These tests reach into core/model/nn and so link torch themselves.
ls_add_gtest(tst_modules SOURCES tst_modules.cpp LIBS ls_model torch LABEL model)
ls_add_gtest(tst_model SOURCES tst_bundle.cpp tst_generator.cpp tst_training.cpp LIBS ls_model torch LABEL model)
