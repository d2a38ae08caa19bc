# stork_dynamics: kinematics, CRBA, RNEA, Jacobians and centroidal dynamics (dynamics/dynamics.h).
add_library(stork_dynamics STATIC dynamics.cc)
target_include_directories(stork_dynamics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(stork_dynamics
  PUBLIC stork_model Eigen3::Eigen stork_types
  PRIVATE stork_warnings)
