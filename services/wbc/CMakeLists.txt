# stork-wbc: the whole-body controller of paper section 3 (docs/wbc.md).
# stork_wbc_core: the pure WBC, its stand planner and the swing reference from a SwingPlan
# (SampleSwingPlan, shared by stork-wbc and the in-process loop) (no DDS).
add_library(stork_wbc_core STATIC
  wbc_config.cc
  stand_planner.cc
  swing_plan_sampling.cc
  whole_body_controller.cc)
target_include_directories(stork_wbc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stork_wbc_core
  PUBLIC stork_dynamics stork_model stork_qp stork_types stork_planner_core Eigen3::Eigen
  PRIVATE stork_config stork_warnings)

# ---- stork-wbc: the process (owner: stack integration; this block only) ----------------------
# IDL <-> core conversions (a library, so tests can use them) and a thin main. The swing
# reference comes from stork::wbc::SampleSwingPlan (stork_wbc_core), as in the in-process loop.
add_library(stork_wbc_conversions STATIC wbc_conversions.cc)
target_link_libraries(stork_wbc_conversions
  PUBLIC stork_wbc_core stork_planner_core stork_dds
  PRIVATE stork_warnings)
add_executable(stork-wbc main.cc)
target_compile_definitions(stork-wbc PRIVATE
  STORK_DEFAULT_WBC_CONFIG="${STORK_SOURCE_DIR}/deploy/config/wbc.yaml")
target_link_libraries(stork-wbc PRIVATE
  stork_wbc_conversions stork_wbc_core stork_dds stork_log stork_rt stork_config CLI11::CLI11
  stork_warnings)
# ---- end stork-wbc ----------------------------------------------------------------------------
