add_library(stork_config STATIC config.cc)
target_include_directories(stork_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(stork_config PUBLIC yaml-cpp Eigen3::Eigen PRIVATE stork_warnings)
