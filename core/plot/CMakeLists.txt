# Drawing and PNG files: the report plots of core/eval and core/inspect on Cairo (raster and SVG
# from the same drawing code, antialiased text) and the project's one PNG reader and writer
# (libpng). Both stay behind this library: its headers include neither.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
ls_add_core_library(plot
  SOURCES canvas.cpp png.cpp
  PUBLIC_LIBS ls_base
  PRIVATE_LIBS PkgConfig::CAIRO PkgConfig::PNG)
