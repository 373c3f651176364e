# Every tests/<kind>/<area>_<name>.cpp is one GoogleTest executable, labelled with its kind
# (unit, verification, regression) and linked to the library of its area (closures, core, dem,
# continuum, compare, report; anything else links the whole app library). Areas with extra needs (MPI runs, data files) add them in
# tests/<area>.cmake, included at the end.
include(GoogleTest)
# The 8 independent DEM runs of the error-honesty tests take about 80 s of two cores; both of its
# tests read them, so they run in one process (ctest -R dem_error_honesty).
set(BEDWAVE_ONE_PROCESS_TESTS dem_error_honesty)
set(BEDWAVE_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
foreach(kind unit verification regression)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*.cpp)
  foreach(src ${_tests})
    get_filename_component(name ${src} NAME_WE)
    set(target test_${name})
    add_executable(${target} ${src})
    # Link only the library the test is about (file prefix), so areas build independently.
    string(REGEX MATCH "^[a-z]+" area ${name})
    if(area STREQUAL "closures")
      set(lib bedwave_closures)
    elseif(area STREQUAL "core")
      set(lib bedwave_core)
    elseif(area STREQUAL "dem")
      set(lib bedwave_dem)
    elseif(area STREQUAL "continuum")
      set(lib bedwave_continuum)
    elseif(area STREQUAL "compare")
      set(lib bedwave_compare)
    elseif(area STREQUAL "report")
      set(lib bedwave_report)
    else()
      set(lib bedwave_app_lib)
    endif()
    target_link_libraries(${target} PRIVATE ${lib} GTest::gtest GTest::gtest_main
                          bedwave_warnings)
    target_compile_definitions(${target} PRIVATE
      BEDWAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      BEDWAVE_BINARY="$<TARGET_FILE:bedwave>")
    if(name IN_LIST BEDWAVE_ONE_PROCESS_TESTS)
      # Its tests share one expensive set of runs (a static cache inside the process): one
      # ctest entry runs them all in one process instead of the runs once per test.
      add_test(NAME ${name} COMMAND ${target})
      set_tests_properties(${name} PROPERTIES LABELS ${kind})
    else()
      gtest_discover_tests(${target} PROPERTIES LABELS ${kind} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endforeach()
file(GLOB _extra CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${_extra})
  include(${f})
endforeach()
# Tests that start several MPI ranks (label "mpi") run alone: two of them side by side put four
# busy-polling ranks on the two cores of the CI machine and each then runs 50x slower.
get_directory_property(_all_tests TESTS)
foreach(t ${_all_tests})
  get_test_property(${t} LABELS _labels)
  if(_labels MATCHES "mpi")
    set_tests_properties(${t} PROPERTIES RUN_SERIAL TRUE)
  endif()
endforeach()
