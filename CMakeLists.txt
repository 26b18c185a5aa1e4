cmake_minimum_required(VERSION 3.25)
project(ListenerStudio VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(LS_BUILD_STUDIO "Build the Qt studio and widget tests" ON)
option(LS_BUILD_FUZZERS "Build the libFuzzer targets with clang (an external sub-build)" ON)
option(LS_BUILD_TESTS "Build the test suite" ON)

# Qt keywords clash with libtorch's slots(); the whole project writes Q_SIGNALS/Q_SLOTS/Q_EMIT.
add_compile_definitions(QT_NO_KEYWORDS)

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET
  libavformat libavcodec libswscale libswresample libavutil)

# Project-wide warning set, applied per target (never through CMAKE_CXX_FLAGS).
add_library(ls_warnings INTERFACE)
target_compile_options(ls_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)

include(cmake/LsHelpers.cmake)

add_subdirectory(core)
if(LS_BUILD_STUDIO)
  add_subdirectory(widgets)
endif()
add_subdirectory(app)

if(LS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
