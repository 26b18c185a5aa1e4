ls_add_core_library(metrics
  SOURCES synchrony.cpp crossproduct.cpp frechet.cpp kmeans.cpp bootstrap.cpp sequencemetrics.cpp
  PUBLIC_LIBS ls_base Eigen3::Eigen)
