# Tests of services/planner (owner: planner developer). The TP-MPC core has no robot-model
# dependency; the same executable also tests the service core (stork_planner, forward kinematics).
add_executable(test_tpmpc unit/test_tpmpc.cc)
target_link_libraries(test_tpmpc PRIVATE
  stork_planner stork_planner_core stork_dynamics stork_model stork_config stork_test_support
  Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_tpmpc TEST_PREFIX "planner:")
