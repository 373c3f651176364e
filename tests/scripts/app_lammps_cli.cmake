# `bedwave run` of SCENE (dem.backend = "lammps") on 1 rank and under mpiexec -n 2: both exit 0,
# write summary.json with the same particles and steps, and agree on the box statistics within
# the statistical tolerance of tests/verification/app_lammps_mpi.cpp (the 2-rank trajectory
# differs from the 1-rank one by amplified round-off; 10 % on temperature and pressure, 2 % on
# U_s, which fluctuates least). Only rank 0 writes OUT (pipeline/stages.cpp).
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
  string(JSON T_${r} GET "${js_${r}}" dem box_average temperature)
  string(JSON p_${r} GET "${js_${r}}" dem box_average pressure)
  string(JSON u_${r} GET "${js_${r}}" dem superficial_velocity)
endforeach()
if(NOT n_r1 EQUAL n_r2 OR NOT steps_r1 EQUAL steps_r2)
  message(FATAL_ERROR "particles ${n_r1}/${n_r2} or steps ${steps_r1}/${steps_r2} differ")
endif()
foreach(q T:0.10 p:0.10 u:0.02)
  string(REPLACE ":" ";" qt ${q})
  list(GET qt 0 name)
  list(GET qt 1 tol)
  set(a ${${name}_r1})
  set(b ${${name}_r2})
  execute_process(COMMAND awk "BEGIN { d = ${a} - ${b}; if (d < 0) d = -d; m = ${a}; if (m < 0) m = -m; exit (d <= ${tol} * m) ? 0 : 1 }"
                  RESULT_VARIABLE close)
  if(NOT close EQUAL 0)
    message(FATAL_ERROR "dem ${name}: 1 rank ${a} vs 2 ranks ${b} (tolerance ${tol} relative)")
  endif()
endforeach()
message(STATUS "LAMMPS backend, 1 vs 2 ranks: T ${T_r1}/${T_r2}, p ${p_r1}/${p_r2}, U_s ${u_r1}/${u_r2}")
