# Interchange formats for animators' tools: glTF 2.0 (Debian's tinygltf) and the ARKit /
# Live Link Face CSV. A performance on a face; no Qt, no torch.
find_package(TinyGLTF REQUIRED)
ls_add_core_library(interchange
  SOURCES gltfexport.cpp arkitcsv.cpp
  PUBLIC_LIBS ls_face ls_motion ls_base
  PRIVATE_LIBS TinyGLTF::TinyGLTF)
