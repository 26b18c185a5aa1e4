# The editing session: clip + model + token track + edits -> listener motion; project files;
# exports. Torch-free (it drives core/model through its public, torch-free headers).
ls_add_core_library(session
  SOURCES clip.cpp session.cpp project.cpp projectfile.cpp sessionexport.cpp modelchoice.cpp
  PUBLIC_LIBS ls_interchange ls_inspect ls_model ls_media ls_audio ls_motion ls_base)
