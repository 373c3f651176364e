# LAMMPS backend of the DEM (dem_lammps/): the 2-rank run (mpiexec -n 2) against 1 rank, and the
# command line under mpiexec through stage "dem" (pipeline/dem_backend.hpp).
if(TARGET test_app_lammps_mpi)
  # The test itself calls MPI (rank, broadcast, barrier).
  target_link_libraries(test_app_lammps_mpi PRIVATE MPI::MPI_CXX)
endif()
# Built with LAMMPS? (dem_lammps/CMakeLists.txt defines BEDWAVE_HAVE_LAMMPS on its target; the
# imported LAMMPS::lammps target itself is visible only in that folder.)
set(_have_lammps FALSE)
if(TARGET bedwave_dem_lammps)
  get_target_property(_defs bedwave_dem_lammps INTERFACE_COMPILE_DEFINITIONS)
  if(_defs MATCHES "BEDWAVE_HAVE_LAMMPS")
    set(_have_lammps TRUE)
  endif()
endif()
if(TARGET test_app_lammps_mpi AND _have_lammps AND MPIEXEC_EXECUTABLE)
  add_test(NAME app_lammps_mpi2
           COMMAND ${MPIEXEC_EXECUTABLE} -n 2 --oversubscribe $<TARGET_FILE:test_app_lammps_mpi>)
  # yield_when_idle: the rank that waits (at a barrier while rank 0 runs alone) sleeps instead
  # of spinning on a core the other rank needs (2 cores, loaded machine).
  set_tests_properties(app_lammps_mpi2 PROPERTIES LABELS "verification;mpi" TIMEOUT 300
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_mpi_yield_when_idle=1")
endif()
# `bedwave run` with dem.backend = "lammps" on 1 and 2 ranks (tests/scripts/app_lammps_cli.cmake).
# Stage "dem" dispatches through pipeline::run_dem_backend (pipeline/dem_backend.hpp).
if(_have_lammps AND MPIEXEC_EXECUTABLE)
  add_test(NAME app_lammps_cli
           COMMAND ${CMAKE_COMMAND} -DBEDWAVE=$<TARGET_FILE:bedwave> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                   -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/data/lammps_small_tw.toml
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_lammps
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/app_lammps_cli.cmake)
  set_tests_properties(app_lammps_cli PROPERTIES LABELS "regression;mpi" TIMEOUT 600)
endif()
