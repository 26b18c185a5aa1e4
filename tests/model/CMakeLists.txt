find_package(Torch REQUIRED)
# Module-level tests reach into core/model/nn and so link torch themselves.
ls_add_gtest(tst_modules SOURCES tst_modules.cpp LIBS ls_model torch LABEL model)
