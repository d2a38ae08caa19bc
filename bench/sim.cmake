# Simulator benchmark (owner: simulator developer): sim_step_us_p50 / _p99.
add_executable(bench_sim ${CMAKE_CURRENT_LIST_DIR}/bench_sim.cc)
target_compile_definitions(bench_sim PRIVATE STORK_SOURCE_DIR="${STORK_SOURCE_DIR}")
target_link_libraries(bench_sim PRIVATE stork_sim_core stork_warnings)
