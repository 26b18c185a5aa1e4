find_package(Torch REQUIRED)
# Public headers (core/model/*.h) are torch-free; torch lives in core/model/nn/ and is linked
# PRIVATE so that nothing above this layer compiles against it.
ls_add_core_library(model
  SOURCES modelconfig.cpp nn/layers.cpp nn/vqvae.cpp nn/predictor.cpp
  PUBLIC_LIBS ls_motion ls_audio
  PRIVATE_LIBS torch)
