# Closures tests differentiate the closures with Eigen's AutoDiffScalar
# (<unsupported/Eigen/AutoDiff>); bedwave_closures itself does not depend on Eigen.
file(GLOB _closures_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/closures_*.cpp)
foreach(src ${_closures_tests})
  get_filename_component(name ${src} NAME_WE)
  target_link_libraries(test_${name} PRIVATE Eigen3::Eigen)
endforeach()
