# ---- DDS-Security system tests (docs/security.md) ---------------------------------------------
# The PKI is generated inside each test with `deploy/stork security init --dir <temp>`.
if(TARGET stork-sim AND TARGET stork-hold-commander)
  add_executable(stork-security-probe system/test_security_probe.cc)
  target_link_libraries(stork-security-probe PRIVATE stork_dds stork_warnings)

  add_executable(test_security system/test_security.cc system/process.cc)
  target_compile_definitions(test_security PRIVATE
    STORK_SIM_EXE="$<TARGET_FILE:stork-sim>"
    STORK_HOLD_COMMANDER_EXE="$<TARGET_FILE:stork-hold-commander>"
    STORK_SECURITY_PROBE_EXE="$<TARGET_FILE:stork-security-probe>"
    STORK_BAG_EXE="$<TARGET_FILE:stork-bag>")
  target_link_libraries(test_security PRIVATE
    stork_dds stork_test_support Catch2::Catch2WithMain stork_warnings)
  add_dependencies(test_security stork-sim stork-hold-commander stork-security-probe stork-bag)
  # Each case bounds its own waits (about 30 s); the capture case needs root for tcpdump.
  catch_discover_tests(test_security PROPERTIES TIMEOUT 180 LABELS system)
endif()
