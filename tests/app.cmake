# The command line under mpirun: `mpiexec -n 2 bedwave run` with the PETSc integrator writes
# one set of outputs (rank 0) equal to the 1-rank run (tests/scripts/app_mpi_compare.cmake compares).
if(MPIEXEC_EXECUTABLE)
  set(_scene ${CMAKE_CURRENT_SOURCE_DIR}/data/mpi_petsc_scene.toml)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/app_mpi)
  add_test(NAME app_mpi2_cli
           COMMAND ${CMAKE_COMMAND} -DBEDWAVE=$<TARGET_FILE:bedwave> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                   -DSCENE=${_scene} -DOUT=${_out}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/app_mpi_compare.cmake)
  set_tests_properties(app_mpi2_cli PROPERTIES LABELS "regression;mpi" TIMEOUT 300)
endif()
