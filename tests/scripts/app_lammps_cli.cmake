# `bedwave run` of SCENE (dem.backend = "lammps") on 1 rank and under mpiexec -n 2: both exit 0,
# write summary.json with the same particles and steps, and agree on the box temperature, the
# pressure and U_s within their standard errors: |a - b| <= 3 sqrt(sem_a^2 + sem_b^2), the sems
# being the runs' own (dem.estimates, block bootstrap). The 2-rank trajectory departs from the
# 1-rank one by amplified round-off (another sub-domain grid, another order of the force sums),
# so the two are two samples of one statistics; treating them as independent makes the bound
# conservative (they share their start, so they differ less than independent runs). A bias of
# the decomposition larger than that (lost ghost forces, a gas sum over one rank only) fails.
# Only rank 0 writes OUT (pipeline/stages.cpp).
file(REMOVE_RECURSE ${OUT}/r1 ${OUT}/r2)
execute_process(COMMAND ${BEDWAVE} -q run ${SCENE} --out ${OUT}/r1 RESULT_VARIABLE rc1)
set(ENV{OMPI_ALLOW_RUN_AS_ROOT} 1)
set(ENV{OMPI_ALLOW_RUN_AS_ROOT_CONFIRM} 1)
set(ENV{OMPI_MCA_mpi_yield_when_idle} 1)
execute_process(COMMAND ${MPIEXEC} -n 2 --oversubscribe ${BEDWAVE} -q run ${SCENE} --out ${OUT}/r2
                RESULT_VARIABLE rc2)
if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0)
  message(FATAL_ERROR "runs failed: 1 rank exit ${rc1}, 2 ranks exit ${rc2}")
endif()
foreach(r r1 r2)
  file(READ ${OUT}/${r}/summary.json js_${r})
  string(JSON n_${r} GET "${js_${r}}" dem particles)
  string(JSON steps_${r} GET "${js_${r}}" dem steps)
  foreach(q T:box_temperature p:box_pressure u:superficial_velocity)
    string(REPLACE ":" ";" qk ${q})
    list(GET qk 0 name)
    list(GET qk 1 key)
    string(JSON ${name}_${r} GET "${js_${r}}" dem estimates ${key} value)
    string(JSON ${name}_sem_${r} GET "${js_${r}}" dem estimates ${key} sem)
  endforeach()
endforeach()
if(NOT n_r1 EQUAL n_r2 OR NOT steps_r1 EQUAL steps_r2)
  message(FATAL_ERROR "particles ${n_r1}/${n_r2} or steps ${steps_r1}/${steps_r2} differ")
endif()
foreach(name T p u)
  set(a ${${name}_r1})
  set(b ${${name}_r2})
  set(sa ${${name}_sem_r1})
  set(sb ${${name}_sem_r2})
  execute_process(COMMAND awk "BEGIN { d = ${a} - ${b}; if (d < 0) d = -d; exit (d <= 3 * sqrt(${sa} * ${sa} + ${sb} * ${sb}) && ${sa} > 0 && ${sb} > 0) ? 0 : 1 }"
                  RESULT_VARIABLE close)
  if(NOT close EQUAL 0)
    message(FATAL_ERROR "dem ${name}: 1 rank ${a} +- ${sa} vs 2 ranks ${b} +- ${sb} (more than 3 combined standard errors apart)")
  endif()
endforeach()
message(STATUS "LAMMPS backend, 1 vs 2 ranks: T ${T_r1}/${T_r2} (+- ${T_sem_r1}/${T_sem_r2}), p ${p_r1}/${p_r2} (+- ${p_sem_r1}/${p_sem_r2}), U_s ${u_r1}/${u_r2} (+- ${u_sem_r1}/${u_sem_r2})")
