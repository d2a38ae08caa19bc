# Tests of services/planner (owner: planner developer).
add_executable(test_tpmpc unit/test_tpmpc.cc)
target_link_libraries(test_tpmpc PRIVATE
  stork_planner_core stork_test_support Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_tpmpc TEST_PREFIX "planner:")
