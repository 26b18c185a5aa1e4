find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Multimedia)
set(CMAKE_AUTOMOC ON)

# The window code is a library so that GUI tests exercise exactly what the executable runs.
add_library(ls_studio_app STATIC
  mainwindow.cpp mainwindow.h studiostyle.cpp studiostyle.h
  studiodocument.cpp studiodocument.h editcommand.cpp editcommand.h
  playback.cpp playback.h takespanel.cpp takespanel.h codebookatlas.cpp codebookatlas.h
  sessionviews.cpp sessionviews.h cueviews.cpp cueviews.h
  clipsources.cpp clipsources.h clipopener.cpp clipopener.h openclipdialog.cpp openclipdialog.h
  studiostatusbar.cpp studiostatusbar.h recovery.cpp recovery.h projectfiles.cpp projectfiles.h
  listenerview.cpp listenerview.h speakervideo.cpp speakervideo.h
  synchronyview.cpp synchronyview.h codebookpanel.cpp codebookpanel.h
  windoweditor.cpp windoweditor.h helpdialogs.cpp helpdialogs.h intensitydialog.cpp intensitydialog.h
  liveeditdialog.cpp liveeditdialog.h steerdialog.cpp steerdialog.h)
target_include_directories(ls_studio_app PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(ls_studio_app PRIVATE LS_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
target_link_libraries(ls_studio_app
  PUBLIC Qt6::Widgets Qt6::Multimedia ls_widgets ls_widgets_mesh ls_session ls_face ls_metrics
         ls_media ls_render ls_track ls_inspect ls_eval
  PRIVATE ls_warnings)

add_executable(listener-studio main.cpp)
target_link_libraries(listener-studio PRIVATE ls_studio_app ls_warnings)
install(TARGETS listener-studio RUNTIME DESTINATION bin)
