# Tests of the simulator core (owner: simulator developer).
foreach(t test_sim_physics test_sim_simulator test_sim_config test_sim_survival test_sim_safe_mode)
  add_executable(${t} unit/${t}.cc)
  target_link_libraries(${t} PRIVATE
    stork_sim_core stork_test_support Catch2::Catch2WithMain stork_warnings)
  catch_discover_tests(${t})
endforeach()
