find_package(Torch REQUIRED)
# CBLAS (Debian's libblas3 interface, OpenBLAS behind it) for nn::batchedMatmul.
find_package(BLAS REQUIRED)
# Public headers (core/model/*.h) are torch-free; torch lives in core/model/nn/ and is linked
# PRIVATE so that nothing above this layer compiles against it.
ls_add_core_library(model
  SOURCES modelconfig.cpp nn/layers.cpp nn/vqvae.cpp nn/predictor.cpp nn/modelbundle.cpp nn/trainer.cpp nn/adamw.cpp nn/generator.cpp nn/benchmark.cpp nn/codebook.cpp
  PUBLIC_LIBS ls_motion ls_audio
  PRIVATE_LIBS torch ${BLAS_LIBRARIES})

# The commit a model is trained from goes into its provenance; refreshed on every build.
add_custom_target(ls_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/lsgitcommit.h
          -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/lsgitcommit.h)
add_dependencies(ls_model ls_git_commit)
target_include_directories(ls_model PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The fused optimiser loop vectorises only without errno-setting sqrt.
set_source_files_properties(nn/adamw.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
