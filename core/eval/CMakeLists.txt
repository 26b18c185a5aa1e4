# The paper's evaluation suite: baselines, the evaluation runner, Table 1/2 reports, and the
# event-locked (per cue) evaluation over whole conversations. Links the model layer's
# torch-free API only (ls_model keeps torch PRIVATE); ls_synth for the event-log types.
ls_add_core_library(eval
  SOURCES baselines.cpp modelmethod.cpp evaluator.cpp evalreport.cpp lineplot.cpp
          cueresponse.cpp cueconversation.cpp cuemethods.cpp cuereport.cpp cuemarks.cpp
          plantedpolicy.cpp
  PUBLIC_LIBS ls_metrics ls_face ls_model ls_motion ls_synth ls_plot)
