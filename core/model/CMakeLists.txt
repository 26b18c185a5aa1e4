find_package(Torch REQUIRED)
# oneDNN (libdnnl-dev; libtorch's own CPU backend library) for the model's matrix products
# (nn::sgemm: nn::dense, nn::batchedMatmul, attention and the predictor step).
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.h REQUIRED)
find_library(DNNL_LIBRARY dnnl REQUIRED)
# OpenMP, libtorch's thread pool: at::parallel_for in our own code is parallel only when it is
# compiled with OpenMP (ATen/ParallelOpenMP.h); without it, it runs the whole range inline.
find_package(OpenMP REQUIRED)
# Gloo's headers (libgloo-dev): libtorch's c10d process groups include them (nn/collective.cpp,
# data-parallel training); the library itself comes with libtorch.
find_path(GLOO_INCLUDE_DIR gloo/config.h)
if(NOT GLOO_INCLUDE_DIR)
  message(FATAL_ERROR "gloo/config.h not found: install libgloo-dev (scripts/install-deps)")
endif()
# Public headers (core/model/*.h) are torch-free; torch lives in core/model/nn/ and is linked
# PRIVATE so that nothing above this layer compiles against it.
ls_add_core_library(model
  SOURCES modelconfig.cpp tokenpick.cpp nn/layers.cpp nn/vqvae.cpp nn/predictor.cpp nn/modelbundle.cpp nn/trainer.cpp nn/adamw.cpp nn/generator.cpp nn/benchmark.cpp nn/codebook.cpp nn/collective.cpp
  PUBLIC_LIBS ls_types ls_motion ls_audio
  PRIVATE_LIBS torch ${DNNL_LIBRARY} OpenMP::OpenMP_CXX)

# The commit a model is trained from goes into its provenance; refreshed on every build.
add_custom_target(ls_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/lsgitcommit.h
          -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/lsgitcommit.h)
add_dependencies(ls_model ls_git_commit)
target_include_directories(ls_model PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${DNNL_INCLUDE_DIR} ${GLOO_INCLUDE_DIR})
# ProcessGroupGloo.hpp declares its class only with USE_C10D_GLOO (libtorch was built with it).
set_source_files_properties(nn/collective.cpp PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
# The fused optimiser loop vectorises only without errno-setting sqrt; compiled without OpenMP
# it runs 3x faster (12 vs 25-44 ms per reference VQ-VAE step, serial or parallel: the loop is
# memory-bound, and GCC's OpenMP outlining costs it its vectorisation).
set_source_files_properties(nn/adamw.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-openmp")
