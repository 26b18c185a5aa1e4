ls_add_core_library(motion
  SOURCES motionsequence.cpp adjustment.cpp normstats.cpp smoothing.cpp l2ldataset.cpp flamejson.cpp
  PUBLIC_LIBS ls_types ls_base Eigen3::Eigen)
