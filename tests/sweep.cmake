# Sweeps and ensembles (issue 7): the CLI test compares serial, --jobs 2 and mpiexec -n 2 runs;
# it learns mpiexec's path here (without MPI the MPI cases skip).
if(TARGET test_app_sweep_cli AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(test_app_sweep_cli PRIVATE BEDWAVE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
