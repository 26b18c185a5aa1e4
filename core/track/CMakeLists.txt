# dlib stays behind this library: only landmarkdetector.cpp includes it; linked PRIVATE.
find_package(Threads REQUIRED)
pkg_check_modules(DLIB REQUIRED IMPORTED_TARGET dlib-1)
ls_add_core_library(track
  SOURCES landmarkdetector.cpp motionfitter.cpp temporalfilter.cpp speakertracker.cpp trackoverlay.cpp
  PUBLIC_LIBS ls_face ls_media ls_motion ls_base
  PRIVATE_LIBS PkgConfig::DLIB Threads::Threads ls_plot)
# dlib's pkg-config file lists BLAS, LAPACK, PNG and JPEG as full paths, which the imported
# target drops; its headers call cblas directly.
target_link_libraries(ls_track PRIVATE ${DLIB_LDFLAGS})
