# libFuzzer targets (configure with -DBEDWAVE_FUZZ=ON and clang; see scripts/fuzz.sh).
# The code under test (bedwave_core, bedwave_closures, and toml++ compiled into scene.cpp) is
# instrumented for coverage (-fsanitize=fuzzer-no-link) and checked by ASan and UBSan; UB
# aborts instead of printing and continuing, so it counts as a finding.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BEDWAVE_FUZZ needs clang (libFuzzer); configure with CXX=clang++ "
                      "(scripts/fuzz.sh does)")
endif()

set(_bedwave_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
foreach(lib bedwave_core bedwave_closures)
  target_compile_options(${lib} PRIVATE ${_bedwave_sanitize} -fsanitize=fuzzer-no-link)
endforeach()

add_executable(scene_fuzz scene_fuzz.cpp)
target_compile_options(scene_fuzz PRIVATE ${_bedwave_sanitize} -fsanitize=fuzzer)
target_link_options(scene_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(scene_fuzz PRIVATE bedwave_core bedwave_closures bedwave_warnings)

add_executable(override_fuzz override_fuzz.cpp)
target_compile_options(override_fuzz PRIVATE ${_bedwave_sanitize} -fsanitize=fuzzer)
target_link_options(override_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(override_fuzz PRIVATE bedwave_core bedwave_closures bedwave_warnings)
