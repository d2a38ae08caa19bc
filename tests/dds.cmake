# ---- tests of common/dds (owner: DDS developer) ----------------------------------------------
add_executable(test_dds unit/test_dds.cc)
target_link_libraries(test_dds PRIVATE
  stork_dds stork_test_support Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_dds PROPERTIES TIMEOUT 60)
