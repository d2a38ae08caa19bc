# stork_loop: the in-process closed loop (sim core -> estimator core -> planner core -> WBC core),
# and the stork-loop executable (docs/wbc.md).
add_library(stork_loop STATIC in_process_loop.cc controller_stack.cc)
target_include_directories(stork_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stork_loop
  PUBLIC stork_sim_core stork_estimator_core stork_planner stork_wbc_core
  PRIVATE stork_warnings)

add_executable(stork-loop main.cc)
target_link_libraries(stork-loop PRIVATE stork_loop CLI11::CLI11 stork_warnings)
target_compile_definitions(stork-loop PRIVATE
  STORK_DEFAULT_CONFIG_DIR="${STORK_SOURCE_DIR}/deploy/config")
