# analysis/: reads snapshots and signals; never steps time, links no engine threading.
add_library(grains_analysis STATIC hessian.cpp spectrum.cpp band_gap.cpp partial_spectrum.cpp
  partial_spectrum_bisection.cpp partial_spectrum_modes.cpp shifted_ldlt.cpp
  vacf.cpp dft.cpp linear_response.cpp switching.cpp voronoi_nkk.cpp knob_placements.cpp
  mechanical_stability.cpp dense_eigensolver.cpp blas_threads.cpp order_parameters.cpp)
target_include_directories(grains_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grains_analysis PUBLIC grains_model Eigen3::Eigen Spectra::Spectra PkgConfig::FFTW3 PRIVATE CGAL::CGAL grains_warnings)
if(GRAINS_LAPACK)
  set_source_files_properties(dense_eigensolver.cpp PROPERTIES COMPILE_DEFINITIONS GRAINS_HAVE_LAPACK)
  target_link_libraries(grains_analysis PRIVATE PkgConfig::LAPACKE PkgConfig::OPENBLAS)
endif()
if(GRAINS_MUMPS)
  set_source_files_properties(shifted_ldlt.cpp PROPERTIES COMPILE_DEFINITIONS GRAINS_HAVE_MUMPS)
  target_include_directories(grains_analysis PRIVATE ${GRAINS_MUMPS_INCLUDE_DIR})
  target_link_libraries(grains_analysis PRIVATE ${GRAINS_DMUMPS_LIBRARY} MPI::MPI_C)
endif()
