# ---- bench_stack (owner: stack integration) --------------------------------------------------
# The four processes over DDS: sensor-to-torque latency in realtime, RTF in lockstep.
if(TARGET stork-sim AND TARGET stork-wbc AND TARGET stork-estimator AND TARGET stork-planner)
  add_executable(bench_stack bench_stack.cc ${STORK_SOURCE_DIR}/tests/system/process.cc)
  target_include_directories(bench_stack PRIVATE ${STORK_SOURCE_DIR}/tests/system)
  target_compile_definitions(bench_stack PRIVATE
    STORK_SOURCE_DIR="${STORK_SOURCE_DIR}"
    STORK_SIM_EXE="$<TARGET_FILE:stork-sim>"
    STORK_ESTIMATOR_EXE="$<TARGET_FILE:stork-estimator>"
    STORK_PLANNER_EXE="$<TARGET_FILE:stork-planner>"
    STORK_WBC_EXE="$<TARGET_FILE:stork-wbc>")
  target_link_libraries(bench_stack PRIVATE stork_dds CLI11::CLI11 stork_warnings)
  add_dependencies(bench_stack stork-sim stork-wbc stork-estimator stork-planner)
endif()
