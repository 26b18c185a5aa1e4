ls_add_gtest(tst_audio
  SOURCES tst_wav.cpp tst_autocorrelation.cpp tst_melspectrogram.cpp tst_waveformpyramid.cpp
  LIBS ls_audio
  LABEL audio)
