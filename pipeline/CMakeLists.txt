# The pipeline: a scene's stages (dem, compare, tfm, stability, continuation, report), the
# sweep runner, the local worker processes and MPI ranks, the DEM realizations. The command line
# (app/) calls it; it calls the engines (dem/, dem_lammps/, continuum/), compare/ and report/.
bedwave_library(NAME bedwave_pipeline
  PUBLIC_LIBS bedwave_dem bedwave_dem_lammps bedwave_continuum bedwave_compare bedwave_report
              bedwave_core
  PRIVATE_LIBS MPI::MPI_CXX)
