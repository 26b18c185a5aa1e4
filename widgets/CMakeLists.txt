# Qt widgets: show plain core data and emit intents (signals); never include app/.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Charts)
set(CMAKE_AUTOMOC ON)

# The 2D studio widgets. Core is used for plain data types only: ls_types (TokenEntry),
# ls_audio (WaveformPyramid), and core/media's VideoFrame header through the include root,
# without linking that layer.
add_library(ls_widgets STATIC
  common/codepalette.cpp common/codepalette.h common/imageconvert.h
  common/timeaxis.cpp common/timeaxis.h
  common/timelinerow.cpp common/timelinerow.h
  common/timeruler.cpp common/timeruler.h
  waveform/waveformview.cpp waveform/waveformview.h
  timeline/tokenalternative.h
  timeline/tokentimeline.cpp timeline/tokentimeline.h
  timeline/probabilityheatmap.cpp timeline/probabilityheatmap.h
  timeline/timelinepanel.cpp timeline/timelinepanel.h
  video/videoview.cpp video/videoview.h
  plots/rollingpearson.cpp plots/rollingpearson.h
  plots/synchronyplots.cpp plots/synchronyplots.h
  transport/transportbar.cpp transport/transportbar.h
  codebook/codebookentry.h codebook/codebookgrid.cpp codebook/codebookgrid.h
  codebook/codemapview.cpp codebook/codemapview.h codebook/codebookdock.cpp codebook/codebookdock.h)
target_include_directories(ls_widgets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ls_widgets
  PUBLIC Qt6::Widgets Qt6::Charts ls_types ls_audio Eigen3::Eigen
  PRIVATE ls_warnings)

# The VTK mesh view is its own target (only it links VTK among the widgets).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mesh/CMakeLists.txt)
  add_subdirectory(mesh)
endif()
