# The codebook inspector (docs/inspector.md): summaries, usage, map, contexts and the report,
# over the torch-free API of core/model (codebook.h) and core/face. No VTK: renders come in as
# images through a callback; PNGs are written with core/render's writePng.
ls_add_core_library(inspect
  SOURCES codesummary.cpp codeusage.cpp codemap.cpp speakercontext.cpp clipdistribution.cpp
          plotcanvas.cpp inspectreport.cpp vqroundtrip.cpp
  PUBLIC_LIBS ls_model ls_face ls_render ls_metrics ls_motion ls_base Eigen3::Eigen)
