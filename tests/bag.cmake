# ---- tests of services/bag (owner: bag developer) ---------------------------------------------
# [unit] the MCAP library: round trips (zstd, lz4, none), CRCs, indexes, truncation + recover,
# IDL/CDR decoding.
add_executable(test_mcap unit/test_mcap.cc)
target_link_libraries(test_mcap PRIVATE
  stork_bag_core stork_mcap stork_msgs stork_test_support Catch2::Catch2WithMain stork_warnings)
catch_discover_tests(test_mcap PROPERTIES TIMEOUT 120)

# [system] stork-bag against real processes: record, SIGINT, SIGKILL + recover, play into a typed
# subscriber, and the reference-reader check with Node + @mcap/core (skipped when absent).
add_executable(bag_test_publisher system/bag_test_publisher.cc)
target_link_libraries(bag_test_publisher PRIVATE stork_dds stork_log CLI11::CLI11 stork_warnings)
add_executable(bag_typed_subscriber system/bag_typed_subscriber.cc)
target_link_libraries(bag_typed_subscriber PRIVATE stork_dds stork_log CLI11::CLI11 stork_warnings)

add_executable(test_bag system/test_bag.cc)
target_link_libraries(test_bag PRIVATE
  stork_bag_core stork_mcap stork_test_support Catch2::Catch2WithMain stork_warnings)
add_dependencies(test_bag stork-bag bag_test_publisher bag_typed_subscriber)
target_compile_definitions(test_bag PRIVATE
  STORK_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  STORK_BAG_NODE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/system/bag_mcap_check.mjs"
  STORK_BAG_NPM_PREFIX="${CMAKE_BINARY_DIR}/npm")
catch_discover_tests(test_bag PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# [system] the recorder under load ("nothing lost", docs/bag.md "Load test"): every topic at 1 kHz
# with the realtime services' QoS, checked against the DDS writers' sequence numbers. The long form
# is `deploy/stork bagload MINUTES`.
add_executable(bag_load_publisher system/bag_load_publisher.cc)
target_link_libraries(bag_load_publisher PRIVATE stork_dds stork_log CLI11::CLI11 stork_warnings)
add_library(stork_bag_load_check STATIC system/bag_load_check.cc)
target_include_directories(stork_bag_load_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/system)
target_link_libraries(stork_bag_load_check PUBLIC stork_bag_core stork_mcap PRIVATE stork_warnings)
add_executable(bag_load_check system/bag_load_check_main.cc)
target_link_libraries(bag_load_check PRIVATE stork_bag_load_check stork_log CLI11::CLI11 stork_warnings)
add_executable(test_bag_load system/test_bag_load.cc system/process.cc)
target_link_libraries(test_bag_load PRIVATE
  stork_bag_load_check stork_bag_core stork_mcap stork_test_support Catch2::Catch2WithMain stork_warnings)
add_dependencies(test_bag_load stork-bag bag_load_publisher)
target_compile_definitions(test_bag_load PRIVATE STORK_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
# ~15 s: 12 s of publishing, start-up, reads of a ~90 MB (uncompressed) recording.
catch_discover_tests(test_bag_load PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE LABELS system)
