add_library(stork_log STATIC log.cc)
target_include_directories(stork_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(stork_log PUBLIC spdlog::spdlog PRIVATE stork_warnings)
