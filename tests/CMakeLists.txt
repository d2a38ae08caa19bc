# Test support shared by every test executable.
add_library(stork_test_support STATIC support/alloc_counter.cc)
target_include_directories(stork_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(stork_test_support PRIVATE stork_warnings)
target_compile_definitions(stork_test_support PUBLIC
  STORK_SOURCE_DIR="${STORK_SOURCE_DIR}"
  STORK_URDF="${STORK_URDF}"
  STORK_MAROS_MESZAROS_DIR="${STORK_SOURCE_DIR}/../shared/data/maros_meszaros")

# One file per area, each owned by the area's developer. Tests carry Catch2 tags:
# [unit] pure code, [integration] in-process loops, [system] real processes over DDS.
include(model.cmake OPTIONAL)
include(dynamics.cmake OPTIONAL)
include(qp.cmake OPTIONAL)
include(config.cmake OPTIONAL)
include(sim.cmake OPTIONAL)
include(dds.cmake OPTIONAL)
include(system.cmake OPTIONAL)
include(planner.cmake OPTIONAL)
include(estimator.cmake OPTIONAL)
include(bag.cmake OPTIONAL)
include(wbc.cmake OPTIONAL)
include(fuzz.cmake OPTIONAL)
include(bad_input.cmake OPTIONAL)
include(stack.cmake OPTIONAL)
include(faults.cmake OPTIONAL)
include(golden.cmake OPTIONAL)
include(security.cmake OPTIONAL)
include(multihost.cmake OPTIONAL)
