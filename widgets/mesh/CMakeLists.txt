# The VTK mesh view (MeshView): VTK in a native QOpenGLWindow inside the widget (STACK.md pitfall 1).
# Only this widget target links VTK. It uses the plain Eigen mesh types of
# core/face/facemodel.h through the include root, without linking core/face.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel RenderingCore
  RenderingOpenGL2 RenderingUI)

add_library(ls_widgets_mesh STATIC meshview.cpp meshview.h)
target_include_directories(ls_widgets_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ls_widgets_mesh
  PUBLIC Qt6::Widgets Qt6::OpenGL Eigen3::Eigen
  PRIVATE ${VTK_LIBRARIES} ls_warnings)
set_target_properties(ls_widgets_mesh PROPERTIES AUTOMOC ON)
vtk_module_autoinit(TARGETS ls_widgets_mesh MODULES ${VTK_LIBRARIES})
