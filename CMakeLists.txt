cmake_minimum_required(VERSION 3.22)
project(grains VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRAINS_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(GRAINS_BUILD_BENCH "Build the Google Benchmark binaries" ON)
option(GRAINS_NATIVE "Tune for this machine's CPU (-march=native): SIMD force loop" ON)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(spectra REQUIRED)
find_package(CGAL REQUIRED)
# Dense eigenproblems through LAPACK (Debian's OpenBLAS and LAPACKE) when both are installed;
# without them the build falls back to Eigen's own (slower) solver.
pkg_check_modules(OPENBLAS IMPORTED_TARGET openblas)
pkg_check_modules(LAPACKE IMPORTED_TARGET lapacke)
if(OPENBLAS_FOUND AND LAPACKE_FOUND)
  set(GRAINS_LAPACK_DEFAULT ON)
else()
  set(GRAINS_LAPACK_DEFAULT OFF)
endif()
option(GRAINS_LAPACK "Dense eigensolver through OpenBLAS + LAPACKE (off: Eigen's solver)"
       ${GRAINS_LAPACK_DEFAULT})
if(GRAINS_LAPACK AND NOT (OPENBLAS_FOUND AND LAPACKE_FOUND))
  message(FATAL_ERROR "GRAINS_LAPACK=ON but openblas or lapacke was not found by pkg-config: "
                      "install libopenblas-dev and liblapacke-dev (scripts/setup does)")
endif()
# Random123 is header-only and ships no CMake or pkg-config file.
find_path(RANDOM123_INCLUDE_DIR NAMES Random123/philox.h)
if(NOT RANDOM123_INCLUDE_DIR)
  message(FATAL_ERROR "Random123 headers (Random123/philox.h) not found: install the Debian package "
                      "librandom123-dev (scripts/setup does), or set RANDOM123_INCLUDE_DIR")
endif()
# Ensembles, sweeps and figures dealt over the ranks of mpirun (apps/parallel/partition.cpp), when Open MPI
# (or another MPI) is installed; without it grains is one process, as before.
enable_language(C) # FindMPI probes its C component with the C compiler
find_package(MPI COMPONENTS C)
option(GRAINS_MPI "Deal ensembles, sweeps and figures over MPI ranks (mpirun)" ${MPI_C_FOUND})
if(GRAINS_MPI AND NOT MPI_C_FOUND)
  message(FATAL_ERROR "GRAINS_MPI=ON but no MPI was found: install libopenmpi-dev and openmpi-bin "
                      "(scripts/setup does)")
endif()
# The partial spectrum's sparse LDL^T through MUMPS (Debian's libmumps-dev, its MPI build, run on
# MPI_COMM_SELF) when MUMPS and MPI are both found; otherwise Eigen's simplicial LDL^T.
find_path(GRAINS_MUMPS_INCLUDE_DIR NAMES dmumps_c.h)
find_library(GRAINS_DMUMPS_LIBRARY NAMES dmumps)
if(GRAINS_MUMPS_INCLUDE_DIR AND GRAINS_DMUMPS_LIBRARY AND MPI_C_FOUND)
  set(GRAINS_MUMPS_DEFAULT ON)
else()
  set(GRAINS_MUMPS_DEFAULT OFF)
endif()
option(GRAINS_MUMPS "Partial spectrum's factorisations through MUMPS (off: Eigen's LDL^T)"
       ${GRAINS_MUMPS_DEFAULT})
if(GRAINS_MUMPS AND NOT GRAINS_MUMPS_DEFAULT)
  message(FATAL_ERROR "GRAINS_MUMPS=ON but dmumps_c.h, libdmumps or MPI was not found: install "
                      "libmumps-dev")
endif()
if(GRAINS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

add_library(grains_warnings INTERFACE)
target_compile_options(grains_warnings INTERFACE -Wall -Wextra -Wpedantic)
# Hot-loop flags: no errno from sqrt (lets it vectorise); no FP contraction, so results do not
# depend on where the compiler chooses to fuse multiply-adds.
add_library(grains_fast INTERFACE)
target_compile_options(grains_fast INTERFACE -fno-math-errno -ffp-contract=off)
if(GRAINS_NATIVE)
  # Wide vectors pay off in the gather-heavy force loop (measured: bench/README.md).
  target_compile_options(grains_fast INTERFACE -march=native -mprefer-vector-width=512)
endif()
if(GRAINS_SANITIZE)
  target_compile_options(grains_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(grains_warnings INTERFACE -fsanitize=address,undefined)
endif()

# engine/model: header-only, no threading; shared by engine and analysis. Its include root holds
# nothing but model/ (a link in the build tree), so analysis cannot reach engine headers.
add_library(grains_model INTERFACE)
set(GRAINS_MODEL_ROOT ${CMAKE_CURRENT_BINARY_DIR}/model_include)
file(MAKE_DIRECTORY ${GRAINS_MODEL_ROOT})
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/engine/model ${GRAINS_MODEL_ROOT}/model SYMBOLIC)
target_include_directories(grains_model INTERFACE ${GRAINS_MODEL_ROOT})

add_library(grains_engine STATIC
  engine/verlet_list.cpp engine/simulation.cpp engine/fire.cpp engine/events.cpp engine/relax.cpp
  engine/fixed_network.cpp engine/pair_force.cpp engine/force_field.cpp engine/verlet_method.cpp
  engine/prescribed_motion.cpp engine/integrator.cpp engine/time_step.cpp
  engine/body_state.cpp engine/rigid_body_method.cpp engine/barostat.cpp engine/piston.cpp
  engine/barostat_method.cpp engine/piston_method.cpp engine/langevin_method.cpp
  engine/bussi_method.cpp)
target_include_directories(grains_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine)
target_include_directories(grains_engine SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(grains_engine PUBLIC grains_model TBB::tbb PRIVATE grains_warnings grains_fast)

add_subdirectory(analysis)
add_subdirectory(apps)

enable_testing()
add_subdirectory(tests)
if(GRAINS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
