add_subdirectory(cli)
if(LS_BUILD_STUDIO)
  add_subdirectory(studio)
endif()
