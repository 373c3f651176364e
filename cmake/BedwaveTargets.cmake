# bedwave_library(NAME <target> [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# One static library per source folder, from the folder's *.cpp (CONFIGURE_DEPENDS so a new
# file is picked up by the next build). Include paths are rooted at the project top, so code
# includes "dem/contact.hpp", "core/scene.hpp", ...
function(bedwave_library)
  cmake_parse_arguments(BL "" "NAME" "PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(NOT _src)
    set(_empty ${CMAKE_CURRENT_BINARY_DIR}/${BL_NAME}_empty.cpp)
    file(WRITE ${_empty} "// ${BL_NAME}: no sources yet\n")
    set(_src ${_empty})
  endif()
  add_library(${BL_NAME} STATIC ${_src})
  target_include_directories(${BL_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${BL_NAME} PUBLIC ${BL_PUBLIC_LIBS} PRIVATE bedwave_warnings ${BL_PRIVATE_LIBS})
endfunction()
