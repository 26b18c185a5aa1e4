ls_add_core_library(metrics
  SOURCES synchrony.cpp crossproduct.cpp frechet.cpp kmeans.cpp bootstrap.cpp sequencemetrics.cpp
  PUBLIC_LIBS ls_base Eigen3::Eigen)
# LAPACK (Debian's liblapack3 over OpenBLAS) for the FD's symmetric eigenvalues; optional.
find_package(LAPACK QUIET)
if(LAPACK_FOUND)
  target_link_libraries(ls_metrics PRIVATE ${LAPACK_LIBRARIES})
  target_compile_definitions(ls_metrics PRIVATE LS_HAVE_LAPACK)
endif()
