# app: the `bedwave` command line (thin: parse, call, print).
add_executable(bedwave main.cpp)
target_link_libraries(bedwave PRIVATE bedwave_app_lib bedwave_warnings)
file(GLOB _app_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _app_src ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
if(NOT _app_src)
  set(_app_src ${CMAKE_CURRENT_BINARY_DIR}/app_empty.cpp)
  file(WRITE ${_app_src} "// app: no sources yet\n")
endif()
# Everything but main() is a library so tests can drive the command line in-process.
add_library(bedwave_app_lib STATIC ${_app_src})
target_include_directories(bedwave_app_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bedwave_app_lib PUBLIC bedwave_pipeline CLI11::CLI11
                      PRIVATE MPI::MPI_CXX bedwave_warnings)
