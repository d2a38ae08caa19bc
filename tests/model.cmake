# Tests of common/model and of the Simbody model builder (owner: dynamics/model developer).
add_executable(test_simbody_model unit/test_simbody_model.cc)
target_link_libraries(test_simbody_model PRIVATE
  stork_simbody_model stork_model stork_types stork_test_support urdfdom::urdfdom_model
  Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_simbody_model)

add_executable(test_model unit/test_model.cc)
target_link_libraries(test_model PRIVATE
  stork_model stork_dynamics stork_types stork_test_support urdfdom::urdfdom_model
  Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_model)
