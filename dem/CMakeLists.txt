# dem: soft-sphere DEM with the 1D gas, observers, checkpoints.
bedwave_library(NAME bedwave_dem
  PUBLIC_LIBS bedwave_closures bedwave_core OpenMP::OpenMP_CXX)
# The engine's loops vectorize with the build machine's vector units (the drift, for one, does
# not vectorize on the x86-64 baseline). Bit-identical to the portable build: -ffp-contract=off
# (top-level CMakeLists.txt), no reassociation, libm called alike (docs/performance.md).
if(BEDWAVE_NATIVE)
  target_compile_options(bedwave_dem PRIVATE -march=native)
endif()
