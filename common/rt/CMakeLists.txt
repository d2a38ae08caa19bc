# stork_rt: memory locking for the realtime processes (docs/realtime.md).
add_library(stork_rt STATIC realtime.cc)
target_include_directories(stork_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(stork_rt PUBLIC spdlog::spdlog PRIVATE stork_warnings)
