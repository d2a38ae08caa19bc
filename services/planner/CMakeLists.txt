# stork-planner: the TP-MPC of paper section 2 (docs/planner.md).

# stork_planner_core: the pure TP-MPC, its hold references and its config (no DDS, no robot model).
add_library(stork_planner_core STATIC tpmpc.cc hold_reference.cc planner_config.cc)
target_include_directories(stork_planner_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stork_planner_core
  PUBLIC stork_qp stork_types Eigen3::Eigen
  PRIVATE stork_config stork_warnings)

# stork_planner: the service core, robot state -> particles (forward kinematics) -> TP-MPC, and
# the stance/CoM references taken from the WBC's config (stand_reference.h) (no DDS).
add_library(stork_planner STATIC particle_state.cc swing_planner.cc stand_reference.cc)
target_include_directories(stork_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stork_planner
  PUBLIC stork_planner_core stork_wbc_core stork_dynamics stork_model stork_types
  PRIVATE stork_warnings)

# The process: IDL <-> core conversions and a thin main.
add_executable(stork-planner main.cc planner_conversions.cc)
target_compile_definitions(stork-planner PRIVATE
  STORK_DEFAULT_PLANNER_CONFIG="${STORK_SOURCE_DIR}/deploy/config/planner.yaml")
target_link_libraries(stork-planner PRIVATE
  stork_planner stork_dds stork_log stork_rt stork_config CLI11::CLI11 stork_warnings)
