# bench_planner: TP-MPC solve time over an impact scenario (owner: planner developer).
add_executable(bench_planner bench_planner.cc)
target_compile_definitions(bench_planner PRIVATE STORK_SOURCE_DIR="${STORK_SOURCE_DIR}")
target_link_libraries(bench_planner PRIVATE stork_planner_core stork_config CLI11::CLI11 stork_warnings)
