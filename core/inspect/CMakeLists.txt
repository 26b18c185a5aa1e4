# The codebook inspector (docs/inspector.md): summaries, usage, map, contexts and the report,
# over the torch-free API of core/model (codebook.h) and core/face. No VTK: renders come in as
# images through a callback; plots are drawn and written by core/plot.
ls_add_core_library(inspect
  SOURCES codesummary.cpp codeusage.cpp codemap.cpp speakercontext.cpp clipdistribution.cpp
          inspectreport.cpp vqroundtrip.cpp codesteering.cpp
  PUBLIC_LIBS ls_model ls_face ls_plot ls_metrics ls_motion ls_base Eigen3::Eigen)
