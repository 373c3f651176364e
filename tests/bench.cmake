# The benchmarks' smoke run (SPEC 9: CI runs only a short version; the numbers come from
# bench/run_bench.sh, never from a test).
if(TARGET dem_bench)
  add_test(NAME bench_dem_smoke COMMAND dem_bench --scene tw --steps 200 --threads 1)
  set_tests_properties(bench_dem_smoke PROPERTIES LABELS bench TIMEOUT 120)
endif()
if(TARGET bedwave_tfm_bench)
  add_test(NAME bench_tfm_smoke COMMAND bedwave_tfm_bench --quick)
  set_tests_properties(bench_tfm_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()
