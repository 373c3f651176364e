# Runs SCENE on 1 rank and on 2 ranks (mpiexec) and compares summary.json's tfm.wave speed and
# amplitude (PETSc reductions in another order: agreement to 1e-8 relative, not bit for bit).
file(REMOVE_RECURSE ${OUT}/r1 ${OUT}/r2)
execute_process(COMMAND ${BEDWAVE} -q run ${SCENE} --out ${OUT}/r1 RESULT_VARIABLE rc1)
set(ENV{OMPI_ALLOW_RUN_AS_ROOT} 1)
set(ENV{OMPI_ALLOW_RUN_AS_ROOT_CONFIRM} 1)
execute_process(COMMAND ${MPIEXEC} -n 2 --oversubscribe ${BEDWAVE} -q run ${SCENE} --out ${OUT}/r2
                RESULT_VARIABLE rc2)
if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0)
  message(FATAL_ERROR "runs failed: 1 rank exit ${rc1}, 2 ranks exit ${rc2}")
endif()
foreach(r r1 r2)
  file(READ ${OUT}/${r}/summary.json js_${r})
  string(JSON speed_${r} GET "${js_${r}}" tfm wave speed)
  string(JSON amp_${r} GET "${js_${r}}" tfm wave amplitude)
endforeach()
# Relative difference |a-b| <= 1e-8 |a| via string-to-number in CMake's floating comparisons.
foreach(q speed amp)
  set(a ${${q}_r1})
  set(b ${${q}_r2})
  if(a STREQUAL b)
    continue()
  endif()
  # CMake has no float arithmetic: let the shell's awk do the comparison.
  execute_process(COMMAND awk "BEGIN { d = ${a} - ${b}; if (d < 0) d = -d; m = ${a}; if (m < 0) m = -m; exit (d <= 1e-8 * m) ? 0 : 1 }"
                  RESULT_VARIABLE close)
  if(NOT close EQUAL 0)
    message(FATAL_ERROR "tfm.wave.${q}: 1 rank ${a} vs 2 ranks ${b}")
  endif()
endforeach()
message(STATUS "1 vs 2 ranks agree: speed ${speed_r1} / ${speed_r2}, amplitude ${amp_r1} / ${amp_r2}")
