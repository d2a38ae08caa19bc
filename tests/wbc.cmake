# Tests of the whole-body controller core and the in-process loop (owner: WBC developer).
if(TARGET stork_wbc_core)
  add_executable(test_wbc unit/test_wbc.cc)
  target_link_libraries(test_wbc PRIVATE
    stork_wbc_core stork_test_support Catch2::Catch2WithMain stork_warnings)
  catch_discover_tests(test_wbc)
endif()
if(TARGET stork_loop AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_loop.cc)
  add_executable(test_loop integration/test_loop.cc)
  target_link_libraries(test_loop PRIVATE
    stork_loop stork_test_support Catch2::Catch2WithMain stork_warnings)
  catch_discover_tests(test_loop)
endif()
# The WBC restart closed loop (simulator core + WBC core, no processes; issue 6 "Faults").
if(TARGET stork_wbc_core AND TARGET stork_sim_core)
  add_executable(test_wbc_resume integration/test_wbc_resume.cc)
  target_link_libraries(test_wbc_resume PRIVATE
    stork_wbc_core stork_sim_core stork_test_support Catch2::Catch2WithMain stork_warnings)
  catch_discover_tests(test_wbc_resume)
endif()
