# stork-estimator: floating-base state from IMU, encoders and foot F/T sensors (docs/estimator.md).
# stork_estimator_core: the pure estimator and its config (no DDS).
add_library(stork_estimator_core STATIC estimator.cc estimator_config.cc)
target_include_directories(stork_estimator_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stork_estimator_core
  PUBLIC stork_dynamics stork_model stork_types Eigen3::Eigen
  PRIVATE stork_config stork_warnings)

# The process: IDL <-> core conversions (a library, so tests can check them) and a thin main.
add_library(stork_estimator_conversions STATIC estimator_conversions.cc)
target_link_libraries(stork_estimator_conversions
  PUBLIC stork_estimator_core stork_dds
  PRIVATE stork_warnings)
add_executable(stork-estimator main.cc)
target_compile_definitions(stork-estimator PRIVATE
  STORK_DEFAULT_ESTIMATOR_CONFIG="${STORK_SOURCE_DIR}/deploy/config/estimator.yaml")
target_link_libraries(stork-estimator PRIVATE
  stork_estimator_conversions stork_estimator_core stork_dds stork_log stork_rt stork_config CLI11::CLI11 stork_warnings)
