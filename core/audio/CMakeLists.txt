ls_add_core_library(audio
  SOURCES audiobuffer.cpp autocorrelation.cpp melspectrogram.cpp waveformpyramid.cpp
  PUBLIC_LIBS ls_base Eigen3::Eigen
  PRIVATE_LIBS PkgConfig::KISSFFT)
