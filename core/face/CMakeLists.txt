# The face models (proxy head, user FLAME file) and face measures. No VTK here: plain Eigen.
ls_add_core_library(face
  SOURCES facemodel.cpp facemeasures.cpp proxyhead.cpp flamemodel.cpp
  PUBLIC_LIBS ls_motion ls_base Eigen3::Eigen)
