cmake_minimum_required(VERSION 3.25)
project(bedwave VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BEDWAVE_WERROR "Treat warnings as errors (on in CI)" OFF)
option(BEDWAVE_TESTS "Build the test suite" ON)
option(BEDWAVE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(BEDWAVE_NATIVE
       "Compile the DEM engine (dem/) for the build machine's CPU (-march=native): the same numbers bit for bit, faster; OFF for a binary that runs on any x86-64"
       ON)

# Warnings for our own targets only (dependencies' headers are SYSTEM). -Wnull-dereference is
# left out: GCC 12 reports it falsely inside libstdc++ containers (vector::data after resize).
add_library(bedwave_warnings INTERFACE)
target_compile_options(bedwave_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
                       -Woverloaded-virtual -Wdouble-promotion
                       -Wimplicit-fallthrough)
if(BEDWAVE_WERROR)
  target_compile_options(bedwave_warnings INTERFACE -Werror)
endif()
# No contraction of a * b + c into a fused multiply-add anywhere: every result is then the same
# with and without -march (the x86-64 baseline has no FMA), so BEDWAVE_NATIVE only changes the
# speed (scripts/check_without_lammps.sh compares a portable build's trajectory with this one's).
add_compile_options(-ffp-contract=off)
if(BEDWAVE_NATIVE)
  message(STATUS "bedwave: the DEM engine is compiled for this CPU (-march=native; "
                 "-DBEDWAVE_NATIVE=OFF for a portable binary, same numbers)")
endif()

# ---- dependencies: Debian packages only, found, never fetched -------------------------------
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(CLI11 REQUIRED CONFIG)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(SUNDIALS 6 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)

# HDF5's C++ API as one imported target.
add_library(bedwave_hdf5 INTERFACE)
target_include_directories(bedwave_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(bedwave_hdf5 INTERFACE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_compile_definitions(bedwave_hdf5 INTERFACE ${HDF5_DEFINITIONS})

# Version string of this build (git describe when available).
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE BEDWAVE_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT BEDWAVE_GIT)
  set(BEDWAVE_GIT "unknown")
endif()
set(BEDWAVE_VERSION_STRING "${PROJECT_VERSION}+${BEDWAVE_GIT}")

include(cmake/BedwaveTargets.cmake)

# ---- one library per folder; dependencies point one way ------------------------------------
# closures <- dem, continuum <- compare <- app ; core is used by all.
add_subdirectory(closures)
add_subdirectory(core)
add_subdirectory(dem)
add_subdirectory(dem_lammps)  # optional LAMMPS backend of the DEM (liblammps-dev)
add_subdirectory(continuum)
add_subdirectory(compare)
add_subdirectory(report)   # rendering of the reports (uses compare/)
add_subdirectory(pipeline) # stages, sweeps, workers, MPI (uses all of the above)
add_subdirectory(app)

# Benchmarks (not tests): bench/CMakeLists.txt (DEM vs LAMMPS) and bench/tfm.cmake (two-fluid
# work-precision), each present once its benchmark exists.
if(EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/bench/tfm.cmake)
  include(bench/tfm.cmake)
endif()

if(BEDWAVE_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(BEDWAVE_FUZZ)
  add_subdirectory(fuzz)
endif()

