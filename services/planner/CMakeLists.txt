# stork-planner: the TP-MPC of paper section 2 (docs/planner.md).
# stork_planner_core: the pure TP-MPC and its reference logic (no DDS, no robot model).
add_library(stork_planner_core STATIC tpmpc.cc hold_reference.cc)
target_include_directories(stork_planner_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stork_planner_core
  PUBLIC stork_qp stork_types Eigen3::Eigen
  PRIVATE stork_warnings)
