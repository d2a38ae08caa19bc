# ---- stork-disturb (owner: DDS developer) ----------------------------------------------------
# Pure argument validation (no DDS), its IDL conversion, and the thin CLI.
add_library(stork_disturb_args STATIC disturb_args.cc)
target_include_directories(stork_disturb_args PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stork_disturb_args PRIVATE stork_warnings)

add_executable(stork-disturb main.cc disturb_msg.cc)
target_link_libraries(stork-disturb PRIVATE
  stork_disturb_args stork_dds stork_log CLI11::CLI11 stork_warnings)
