# ---- balance-stack system tests: the four processes over DDS (owner: stack integration) -------
if(TARGET stork-sim AND TARGET stork-wbc AND TARGET stork-estimator AND TARGET stork-planner
   AND TARGET stork_loop)
  add_executable(test_stack system/test_stack.cc system/process.cc system/quiet_test_log.cc
    ${STORK_SOURCE_DIR}/services/planner/planner_conversions.cc)
  target_compile_definitions(test_stack PRIVATE
    STORK_SIM_EXE="$<TARGET_FILE:stork-sim>"
    STORK_ESTIMATOR_EXE="$<TARGET_FILE:stork-estimator>"
    STORK_PLANNER_EXE="$<TARGET_FILE:stork-planner>"
    STORK_WBC_EXE="$<TARGET_FILE:stork-wbc>")
  target_link_libraries(test_stack PRIVATE
    stork_loop stork_wbc_conversions stork_planner stork_dds stork_test_support Catch2::Catch2WithMain stork_warnings)
  target_include_directories(test_stack PRIVATE ${STORK_SOURCE_DIR}/services/planner)
  add_dependencies(test_stack stork-sim stork-wbc stork-estimator stork-planner)
  # Each case bounds itself (lockstep ~60 s, realtime ~20 s on this machine).
  catch_discover_tests(test_stack PROPERTIES TIMEOUT 420 LABELS system)
endif()
