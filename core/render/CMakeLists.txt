# VTK stays behind this library: public headers are VTK-free, VTK is linked PRIVATE.
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel RenderingCore RenderingOpenGL2 IOImage)
find_package(X11 REQUIRED)
ls_add_core_library(render
  SOURCES facerenderer.cpp performancevideo.cpp x11display.cpp
  PUBLIC_LIBS ls_face ls_media ls_motion ls_base
  PRIVATE_LIBS ${VTK_LIBRARIES} X11::X11)
vtk_module_autoinit(TARGETS ls_render MODULES ${VTK_LIBRARIES})
