# core: scene parsing and validation, units, HDF5/JSON output, progress. Used by all.
bedwave_library(NAME bedwave_core
  PUBLIC_LIBS bedwave_closures bedwave_hdf5 nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE_LIBS PkgConfig::TOMLPP)
target_compile_definitions(bedwave_core PRIVATE BEDWAVE_VERSION="${BEDWAVE_VERSION_STRING}")
