# compare: branch split, KTGM vs DEM, viscosity estimates, fits, closed loop, report.
# bedwave_continuum: the closed loop (closed_loop.cpp) runs the two-fluid model; continuum
# itself depends on neither dem nor compare.
bedwave_library(NAME bedwave_compare
  PUBLIC_LIBS bedwave_closures bedwave_core bedwave_continuum
  PRIVATE_LIBS GSL::gsl)
