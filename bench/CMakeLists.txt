# Benchmarks (SPEC 9). The DEM throughput benchmark executable; bench/run_bench.sh runs it
# against LAMMPS. Included from the top CMakeLists.txt with add_subdirectory(bench).
add_executable(dem_bench dem_bench.cpp)
target_link_libraries(dem_bench PRIVATE bedwave_dem bedwave_warnings)
# What the machine's cores do for threads (cache-line latency, a two-thread streaming sweep).
add_executable(machine_probe machine_probe.cpp)
target_link_libraries(machine_probe PRIVATE OpenMP::OpenMP_CXX bedwave_warnings)
