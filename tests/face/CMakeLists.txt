ls_add_gtest(tst_face
  SOURCES tst_proxyhead.cpp tst_facemeasures.cpp tst_flamemodel.cpp
  LIBS ls_face LABEL face)
