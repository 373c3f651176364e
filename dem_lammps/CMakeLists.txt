# dem_lammps: the LAMMPS backend of the DEM (dem.backend = "lammps"), optional. With the Debian
# package liblammps-dev (CMake package LAMMPS, target LAMMPS::lammps) it builds the backend and
# defines BEDWAVE_HAVE_LAMMPS; without it the library still builds and the backend is refused at
# run time with a named error (lammps_backend_available() = false). bedwave_dem never depends on
# LAMMPS: only this folder (and the app that links it) does.
find_package(LAMMPS CONFIG QUIET)
bedwave_library(NAME bedwave_dem_lammps PUBLIC_LIBS bedwave_dem bedwave_core)
if(TARGET LAMMPS::lammps)
  target_link_libraries(bedwave_dem_lammps PRIVATE LAMMPS::lammps MPI::MPI_CXX)
  target_compile_definitions(bedwave_dem_lammps PUBLIC BEDWAVE_HAVE_LAMMPS=1)
  message(STATUS "bedwave: LAMMPS ${LAMMPS_VERSION} found, dem.backend = \"lammps\" available")
else()
  message(STATUS "bedwave: LAMMPS (liblammps-dev) not found, dem.backend = \"lammps\" refused at run time")
endif()
