# stork-exp-push: the in-process loop's tick (services/loop/in_process_loop.cc) with a PushSpec on
# the torso instead of the ball, for `deploy/stork experiment push` (stork-loop has no push option).
if(TARGET stork_loop)
  add_executable(stork-exp-push ${CMAKE_CURRENT_LIST_DIR}/push_runner.cc)
  target_link_libraries(stork-exp-push PRIVATE stork_loop CLI11::CLI11 stork_warnings)
endif()
