# ---- bad-input system test (docs/robustness.md) -----------------------------------------------
# [system] every Stork executable that exists here, run with bad flags and bad config/URDF files:
# exit 2, a message naming the argument/file/line/field, no start. Executables are optional:
# each one the build has is passed as STORK_<NAME>_EXE.
add_executable(test_bad_input system/test_bad_input.cc system/process.cc)
target_link_libraries(test_bad_input PRIVATE stork_test_support Catch2::Catch2WithMain stork_warnings)
foreach(exe stork-sim stork-disturb stork-estimator stork-planner stork-wbc stork-bag stork-loop)
  if(TARGET ${exe})
    string(TOUPPER "${exe}" macro)
    string(REPLACE "-" "_" macro "${macro}")
    target_compile_definitions(test_bad_input PRIVATE ${macro}_EXE="$<TARGET_FILE:${exe}>")
    add_dependencies(test_bad_input ${exe})
  endif()
endforeach()
catch_discover_tests(test_bad_input PROPERTIES TIMEOUT 300 LABELS system)
