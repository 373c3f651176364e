# Two-fluid work-precision benchmark (SPEC 9; docs/numerics.md). Included from the top
# CMakeLists.txt; bench/run_tfm_bench.sh builds and runs it.
add_executable(bedwave_tfm_bench ${PROJECT_SOURCE_DIR}/bench/tfm_bench.cpp)
target_link_libraries(bedwave_tfm_bench PRIVATE bedwave_continuum bedwave_warnings)
