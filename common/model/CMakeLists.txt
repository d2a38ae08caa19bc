# stork_model: URDF -> kinematic tree with a floating base (see model/model.h).
add_library(stork_model STATIC model.cc urdf_checks.cc)
target_include_directories(stork_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(stork_model
  PUBLIC Eigen3::Eigen stork_types
  PRIVATE urdfdom::urdfdom_model stork_warnings)
