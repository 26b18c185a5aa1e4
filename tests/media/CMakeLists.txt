ls_add_gtest(tst_media
  SOURCES tst_media.cpp
  LIBS ls_media
  LABEL media)
