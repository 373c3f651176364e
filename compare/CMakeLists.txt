# compare: branch split, KTGM vs DEM, viscosity estimates, fits, report.
bedwave_library(NAME bedwave_compare
  PUBLIC_LIBS bedwave_closures bedwave_core bedwave_continuum
  PRIVATE_LIBS GSL::gsl)
