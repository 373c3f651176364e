# continuum: 1D two-fluid model, IDA and PETSc TS backends, linear stability, continuation.
# Must not depend on dem/.
bedwave_library(NAME bedwave_continuum
  PUBLIC_LIBS bedwave_closures bedwave_core Eigen3::Eigen
  PRIVATE_LIBS SUNDIALS::ida_shared SUNDIALS::sunlinsolklu_shared SUNDIALS::sunlinsolband_shared
               SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixsparse_shared
               SUNDIALS::sunmatrixband_shared SUNDIALS::nvecserial_shared
               PkgConfig::PETSC MPI::MPI_CXX GSL::gsl)
