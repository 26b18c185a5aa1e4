ls_add_gtest(tst_session SOURCES tst_session.cpp LIBS ls_session LABEL session)
