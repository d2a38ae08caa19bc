# ---- bench_dds (owner: DDS developer) --------------------------------------------------------
# DDS round trip between two processes with Stork's realtime QoS vs a raw UDP ping-pong.
add_executable(bench_dds bench_dds.cc)
target_link_libraries(bench_dds PRIVATE stork_dds stork_log CLI11::CLI11 stork_warnings)
