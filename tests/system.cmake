# ---- system tests: real processes over DDS (owner: DDS developer) -----------------------------
# The test-only hold commander stands in for the balance stack.
if(TARGET stork_sim_core AND TARGET stork-sim)
  add_executable(stork-hold-commander system/hold_commander.cc)
  target_compile_definitions(stork-hold-commander PRIVATE STORK_SOURCE_DIR="${STORK_SOURCE_DIR}")
  target_link_libraries(stork-hold-commander PRIVATE
    stork_sim_core stork_dds stork_log CLI11::CLI11 stork_warnings)

  add_executable(test_system system/test_system.cc system/process.cc system/quiet_test_log.cc)
  target_compile_definitions(test_system PRIVATE
    STORK_SIM_EXE="$<TARGET_FILE:stork-sim>"
    STORK_HOLD_COMMANDER_EXE="$<TARGET_FILE:stork-hold-commander>"
    STORK_DISTURB_EXE="$<TARGET_FILE:stork-disturb>")
  target_link_libraries(test_system PRIVATE
    stork_dds stork_test_support Catch2::Catch2WithMain stork_warnings)
  add_dependencies(test_system stork-sim stork-hold-commander stork-disturb)
  # Each test case is its own process with its own DDS domains; each bounds itself well below this.
  catch_discover_tests(test_system PROPERTIES TIMEOUT 120 LABELS system)
endif()
