ls_add_core_library(synth
  SOURCES synthconfig.cpp speechanalysis.cpp conversation.cpp corpus.cpp
  PUBLIC_LIBS ls_motion ls_audio)
