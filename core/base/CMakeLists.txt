ls_add_core_library(base
  SOURCES error.cpp progress.cpp npyarray.cpp npz.cpp fileio.cpp json.cpp log.cpp rng.cpp
    memorytuning.cpp cpuset.cpp
  PUBLIC_LIBS nlohmann_json::nlohmann_json
  PRIVATE_LIBS PkgConfig::LIBZIP)
