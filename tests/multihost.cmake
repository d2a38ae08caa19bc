# ---- two hosts on one machine (issue 6 "Across hosts"; owner: lead) ----------------------------
# stork-netdelay: the delayed Ethernet link between the namespaces (user-space netem delay).
add_executable(stork-netdelay system/netdelay.cc)
target_link_libraries(stork-netdelay PRIVATE stork_warnings)
if(TARGET stork-sim AND TARGET stork-wbc AND TARGET stork-estimator AND TARGET stork-planner
   AND TARGET stork-bag)
  add_executable(test_multihost system/test_multihost.cc system/process.cc)
  target_compile_definitions(test_multihost PRIVATE
    STORK_SIM_EXE="$<TARGET_FILE:stork-sim>"
    STORK_ESTIMATOR_EXE="$<TARGET_FILE:stork-estimator>"
    STORK_PLANNER_EXE="$<TARGET_FILE:stork-planner>"
    STORK_WBC_EXE="$<TARGET_FILE:stork-wbc>"
    STORK_BAG_EXE="$<TARGET_FILE:stork-bag>"
    STORK_NETDELAY_EXE="$<TARGET_FILE:stork-netdelay>")
  target_link_libraries(test_multihost PRIVATE stork_test_support Catch2::Catch2WithMain stork_warnings)
  add_dependencies(test_multihost stork-sim stork-wbc stork-estimator stork-planner stork-bag stork-netdelay)
  # One case, ~15 s (8 s realtime run + start-up and export).
  catch_discover_tests(test_multihost PROPERTIES TIMEOUT 180 LABELS system)
endif()
