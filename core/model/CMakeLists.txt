find_package(Torch REQUIRED)
# Public headers (core/model/*.h) are torch-free; torch lives in core/model/nn/ and is linked
# PRIVATE so that nothing above this layer compiles against it.
ls_add_core_library(model
  SOURCES modelconfig.cpp nn/layers.cpp nn/vqvae.cpp nn/predictor.cpp nn/modelbundle.cpp nn/trainer.cpp nn/generator.cpp nn/benchmark.cpp
  PUBLIC_LIBS ls_motion ls_audio
  PRIVATE_LIBS torch)

# The commit a model was trained from goes into its provenance.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE LS_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(LS_GIT_COMMIT)
  set_source_files_properties(nn/trainer.cpp PROPERTIES COMPILE_DEFINITIONS LS_GIT_COMMIT="${LS_GIT_COMMIT}")
endif()
