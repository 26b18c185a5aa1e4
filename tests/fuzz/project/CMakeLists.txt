cmake_minimum_required(VERSION 3.25)
project(ListenerStudioFuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)
set(SRC ${LS_SOURCE_DIR}/core)
set(SAN -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
set(SAN_LIB -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
# The torch-free readers of user files, instrumented, compiled once for every target.
add_library(ls_fuzz_core STATIC
  ${SRC}/base/npyarray.cpp ${SRC}/base/npz.cpp ${SRC}/base/error.cpp ${SRC}/base/fileio.cpp
  ${SRC}/base/json.cpp ${SRC}/base/rng.cpp
  ${SRC}/motion/flamejson.cpp ${SRC}/motion/motionsequence.cpp ${SRC}/motion/l2ldataset.cpp
  ${SRC}/motion/adjustment.cpp
  ${SRC}/motion/normstats.cpp
  ${SRC}/audio/audiobuffer.cpp ${SRC}/audio/melspectrogram.cpp
  ${SRC}/synth/synthconfig.cpp ${SRC}/model/modelconfig.cpp ${SRC}/session/projectfile.cpp)
target_include_directories(ls_fuzz_core PUBLIC ${LS_SOURCE_DIR})
target_compile_options(ls_fuzz_core PRIVATE ${SAN_LIB} -g)
target_link_libraries(ls_fuzz_core PUBLIC PkgConfig::LIBZIP PkgConfig::KISSFFT
  nlohmann_json::nlohmann_json Eigen3::Eigen)
foreach(target fuzz_npy fuzz_npz fuzz_flame_json fuzz_project fuzz_wav fuzz_synth_config
               fuzz_model_config)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/../${target}.cpp)
  target_compile_options(${target} PRIVATE ${SAN} -g)
  target_link_options(${target} PRIVATE ${SAN})
  target_link_libraries(${target} PRIVATE ls_fuzz_core)
endforeach()

# The model bundle reader needs the model itself (libtorch): its sources compiled here with the
# same instrumentation (torch itself is not instrumented).
find_package(Torch REQUIRED)
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.h REQUIRED)
find_library(DNNL_LIBRARY dnnl REQUIRED)
add_library(ls_fuzz_model STATIC
  ${SRC}/model/nn/modelbundle.cpp ${SRC}/model/nn/vqvae.cpp ${SRC}/model/nn/predictor.cpp
  ${SRC}/model/nn/layers.cpp)
target_include_directories(ls_fuzz_model PRIVATE ${DNNL_INCLUDE_DIR})
target_compile_options(ls_fuzz_model PRIVATE ${SAN_LIB} -g)
# layers.cpp asks OpenMP for its thread count: libtorch's own runtime (GNU libgomp).
target_link_libraries(ls_fuzz_model PUBLIC ls_fuzz_core torch ${DNNL_LIBRARY} gomp)
add_executable(fuzz_bundle ${CMAKE_CURRENT_SOURCE_DIR}/../fuzz_bundle.cpp)
target_compile_options(fuzz_bundle PRIVATE ${SAN} -g)
target_link_options(fuzz_bundle PRIVATE ${SAN})
target_link_libraries(fuzz_bundle PRIVATE ls_fuzz_model)
