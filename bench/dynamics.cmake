# bench_dynamics: dyn::Update vs Simbody for one WBC tick (owner: dynamics/model developer).
add_executable(bench_dynamics bench_dynamics.cc)
target_link_libraries(bench_dynamics PRIVATE
  stork_dynamics stork_model stork_simbody_model stork_types CLI11::CLI11 stork_warnings)
target_compile_definitions(bench_dynamics PRIVATE STORK_URDF="${STORK_URDF}")
