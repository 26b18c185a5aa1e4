ls_add_core_library(metrics
  SOURCES synchrony.cpp
  PUBLIC_LIBS ls_base)
