add_executable(listener-cli main.cpp synthcommand.cpp infocommand.cpp traincommand.cpp generatecommand.cpp benchcommand.cpp evaluatecommand.cpp cueevalcommand.cpp benchevalcommand.cpp rendercommand.cpp trackcommand.cpp inspectcommand.cpp cliprogress.cpp faceoption.cpp launcher.cpp benchdistcommand.cpp exportcommand.cpp)
target_link_libraries(listener-cli PRIVATE ls_synth ls_media ls_model ls_metrics ls_eval ls_face ls_interchange ls_render ls_track ls_inspect CLI11::CLI11 ls_warnings)
target_include_directories(listener-cli PRIVATE ${PROJECT_SOURCE_DIR})
install(TARGETS listener-cli RUNTIME DESTINATION bin)
