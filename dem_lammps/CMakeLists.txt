# dem_lammps: the LAMMPS backend of the DEM (dem.backend = "lammps"), optional. With the Debian
# packages liblammps-dev and lammps (CMake package LAMMPS, target LAMMPS::lammps) it builds the
# backend and defines BEDWAVE_HAVE_LAMMPS; without them the library still builds and the backend
# is refused at run time with a named error (lammps_backend_available() = false). bedwave_dem
# never depends on LAMMPS: only this folder (and the app that links it) does.
#
# BEDWAVE_LAMMPS: AUTO (default: use LAMMPS when its package loads), ON (required), OFF (never;
# CI builds this variant too, tests/build_variants.cmake).
set(BEDWAVE_LAMMPS AUTO CACHE STRING "LAMMPS DEM backend: AUTO, ON or OFF")
set_property(CACHE BEDWAVE_LAMMPS PROPERTY STRINGS AUTO ON OFF)

set(_lammps_ok FALSE)
set(_lammps_why "BEDWAVE_LAMMPS=OFF")
if(NOT BEDWAVE_LAMMPS STREQUAL "OFF")
  # A broken package config is a fatal configure error even under QUIET, so load it in a child
  # configure first (cmake/probe_lammps/CMakeLists.txt explains the Debian case).
  set(_probe_dir ${CMAKE_BINARY_DIR}/probe_lammps)
  execute_process(
    COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR}/cmake/probe_lammps -B ${_probe_dir}
            -DCMAKE_C_COMPILER=${CMAKE_C_COMPILER} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
            "-DCMAKE_PREFIX_PATH=${CMAKE_PREFIX_PATH}"
    RESULT_VARIABLE _probe_rc OUTPUT_VARIABLE _probe_out ERROR_VARIABLE _probe_err)
  if(_probe_rc EQUAL 0)
    find_package(LAMMPS CONFIG QUIET)
    if(TARGET LAMMPS::lammps)
      set(_lammps_ok TRUE)
    else()
      set(_lammps_why "the LAMMPS package loads but defines no LAMMPS::lammps")
    endif()
  elseif(_probe_err MATCHES "LAMMPS::lmp\"? references the file")
    set(_lammps_why "liblammps-dev is installed but its CMake package needs /usr/bin/lmp: apt-get install lammps")
  else()
    set(_lammps_why "liblammps-dev (with lammps) not found")
  endif()
  if(NOT _lammps_ok AND BEDWAVE_LAMMPS STREQUAL "ON")
    message(FATAL_ERROR "bedwave: BEDWAVE_LAMMPS=ON but ${_lammps_why}\n${_probe_err}")
  endif()
endif()

bedwave_library(NAME bedwave_dem_lammps PUBLIC_LIBS bedwave_dem bedwave_core)
if(_lammps_ok)
  # dl: dem_lammps/lammps_checkpoint.cpp looks up a LAMMPS symbol (Pair::instance_total).
  target_link_libraries(bedwave_dem_lammps PRIVATE LAMMPS::lammps MPI::MPI_CXX ${CMAKE_DL_LIBS})
  target_compile_definitions(bedwave_dem_lammps PUBLIC BEDWAVE_HAVE_LAMMPS=1)
  message(STATUS "bedwave: LAMMPS ${LAMMPS_VERSION} found, dem.backend = \"lammps\" available")
else()
  message(STATUS "bedwave: LAMMPS backend OFF (${_lammps_why}); dem.backend = \"lammps\" is refused at run time")
endif()
