# The paper's evaluation suite: baselines, the evaluation runner, Table 1/2 reports. Links the
# model layer's torch-free API only (ls_model keeps torch PRIVATE).
find_package(ZLIB REQUIRED)
ls_add_core_library(eval
  SOURCES baselines.cpp modelmethod.cpp evaluator.cpp evalreport.cpp lineplot.cpp
  PUBLIC_LIBS ls_metrics ls_face ls_model ls_motion
  PRIVATE_LIBS ZLIB::ZLIB)
