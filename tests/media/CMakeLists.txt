ls_add_gtest(tst_media
  SOURCES tst_media.cpp
  LIBS ls_media
  LABEL media)
ls_add_gtest(tst_videowriter
  SOURCES tst_videowriter.cpp
  LIBS ls_media
  LABEL media)
