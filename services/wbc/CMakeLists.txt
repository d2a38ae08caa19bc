# stork-wbc: the whole-body controller of paper section 3 (docs/wbc.md).
# stork_wbc_core: the pure WBC and its stand planner (no DDS).
add_library(stork_wbc_core STATIC
  wbc_config.cc
  stand_planner.cc
  whole_body_controller.cc)
target_include_directories(stork_wbc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stork_wbc_core
  PUBLIC stork_dynamics stork_model stork_qp stork_types Eigen3::Eigen
  PRIVATE stork_config stork_warnings)
