# dem: soft-sphere DEM with the 1D gas, observers, checkpoints.
bedwave_library(NAME bedwave_dem
  PUBLIC_LIBS bedwave_closures bedwave_core OpenMP::OpenMP_CXX)
