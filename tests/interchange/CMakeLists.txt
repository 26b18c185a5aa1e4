find_package(TinyGLTF REQUIRED)
ls_add_gtest(tst_interchange
  SOURCES tst_gltfexport.cpp tst_arkitcsv.cpp
  LIBS ls_interchange TinyGLTF::TinyGLTF LABEL interchange)
