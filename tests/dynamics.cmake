# Tests of common/dynamics against Simbody (owner: dynamics/model developer).
add_executable(test_dynamics unit/test_dynamics.cc)
target_link_libraries(test_dynamics PRIVATE
  stork_dynamics stork_model stork_simbody_model stork_types stork_test_support
  Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_dynamics)
