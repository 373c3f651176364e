# continuum: the PETSc TS backend distributed over 2 MPI ranks must agree with the same
# integration on 1 rank (ContinuumPetsc.OneRankAndAllRanksAgree compares PETSC_COMM_WORLD with
# PETSC_COMM_SELF on every rank; BEDWAVE_EXPECT_RANKS makes it check that it really got 2).
if(TARGET test_continuum_petsc_agreement AND MPIEXEC_EXECUTABLE)
  add_test(NAME continuum_petsc_mpi2
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --allow-run-as-root
                   $<TARGET_FILE:test_continuum_petsc_agreement>
                   --gtest_filter=ContinuumPetsc.OneRankAndAllRanksAgree)
  set_tests_properties(continuum_petsc_mpi2 PROPERTIES
                       LABELS "verification;mpi"
                       ENVIRONMENT "BEDWAVE_EXPECT_RANKS=2"
                       TIMEOUT 300)
endif()
