# bench_planner: TP-MPC solve time over recorded ball-impact scenarios (owner: controller
# developer; docs/planner.md). The scenarios come from the in-process loop (impact_scenario.h).
add_executable(bench_planner bench_planner.cc)
target_compile_definitions(bench_planner PRIVATE STORK_SOURCE_DIR="${STORK_SOURCE_DIR}")
target_link_libraries(bench_planner PRIVATE stork_loop stork_config CLI11::CLI11 stork_warnings)
