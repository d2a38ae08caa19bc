# bench_wbc: WBC tick time over recorded ball-impact scenarios and the in-process loop's
# real-time factor (owner: controller developer; docs/wbc.md, docs/performance.md).
add_executable(bench_wbc bench_wbc.cc)
target_compile_definitions(bench_wbc PRIVATE STORK_SOURCE_DIR="${STORK_SOURCE_DIR}")
target_link_libraries(bench_wbc PRIVATE stork_loop stork_config CLI11::CLI11 stork_warnings)
