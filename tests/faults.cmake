# ---- fault tests of the realtime stack (owner: stack integration; docs/realtime.md) ------------
# Each case runs `deploy/stork up --mode realtime` from this build, kills or starves one process and
# reads the logs; bounded by --duration (12-16 s of realtime each).
if(TARGET stork-sim AND TARGET stork-wbc AND TARGET stork-estimator AND TARGET stork-planner
   AND TARGET stork-bag)
  add_executable(test_faults system/test_faults.cc system/process.cc)
  target_compile_definitions(test_faults PRIVATE
    STORK_SIM_EXE="$<TARGET_FILE:stork-sim>"
    STORK_ESTIMATOR_EXE="$<TARGET_FILE:stork-estimator>"
    STORK_BAG_EXE="$<TARGET_FILE:stork-bag>")
  target_link_libraries(test_faults PRIVATE stork_test_support Catch2::Catch2WithMain Threads::Threads stork_warnings)
  target_include_directories(test_faults PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/system)
  add_dependencies(test_faults stork-sim stork-wbc stork-estimator stork-planner stork-bag)
  catch_discover_tests(test_faults PROPERTIES TIMEOUT 300 LABELS system)
endif()
