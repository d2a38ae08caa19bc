# ---- tests of services/estimator (owner: estimator developer) --------------------------------
add_executable(test_estimator unit/test_estimator.cc)
target_link_libraries(test_estimator PRIVATE
  stork_estimator_core stork_config stork_test_support Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_estimator)

# The estimator on the simulator core's samples (needs stork_sim_core).
if(TARGET stork_sim_core)
  add_executable(test_estimator_sim integration/test_estimator_sim.cc)
  target_link_libraries(test_estimator_sim PRIVATE
    stork_estimator_core stork_sim_core stork_test_support Catch2::Catch2WithMain stork_warnings)
  catch_discover_tests(test_estimator_sim PROPERTIES TIMEOUT 600)
endif()

# The process's IDL <-> core conversions.
add_executable(test_estimator_conversions unit/test_estimator_conversions.cc)
target_link_libraries(test_estimator_conversions PRIVATE
  stork_estimator_conversions stork_test_support Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_estimator_conversions)
